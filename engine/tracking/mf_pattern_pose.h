#pragma once
// The rigid motion of the MF pattern seen in one view, for object detection's per-frame MF
// consensus (arrival_trajectory.h). A panel that arrives turned or shifted in depth from its init
// pose shows its MF pattern deformed projectively (one side nearer the camera: a keystone), and a
// curved panel adds a parallax that grows with each MF's depth; an affine image model of the MF
// offsets leaves up to 6.8 px there (truth of the turned fender, 15 deg, dz -20 cm, conveyor at
// 10 deg; 6.2 px at 30 deg, +40 cm), three times the per-frame consensus tolerance, so at most
// 4 of its 10 MFs agreed on any affine motion even without measurement error. The set-up's 3D
// MFs moved rigidly and projected through the view's camera are exact whatever the pose.

#include <vector>

#include "engine/geometry/camera.h"
#include "engine/geometry/types.h"

namespace pm {

// One view's MF pattern: its camera and the MFs' set-up 3D positions in that camera's frame.
struct PatternView {
  PinholeCamera camera;
  std::vector<Vec3> points;   // metres, camera frame (InitializationData::mf_3d moved to the view)
  std::vector<Vec2> init_px;  // camera.project(points): the offsets are measured from these
  Vec3 centroid = Vec3::Zero();
  bool empty() const { return points.empty(); }
};

PatternView makePatternView(const PinholeCamera& camera, const std::vector<Vec3>& points);

struct PatternPose {
  bool ok = false;
  Vec3 rotation = Vec3::Zero();     // rotation vector (rad) about the pattern's centroid
  Vec3 translation = Vec3::Zero();  // of the centroid, metres, camera frame
  std::vector<Vec2> offsets;        // per MF: projection after the motion - init projection (px)
  double rotationDeg() const;
};

// Least squares (Gauss-Newton, Levenberg-damped) on the offsets of the MFs flagged in `use` (at
// least 4: a rigid motion has 6 degrees of freedom), starting from the rotation and depth shift of
// `start` (none: the init pose) with the pattern's centroid moved by the image offset
// `start_offset` (px).
PatternPose fitPatternPose(const PatternView& view, const std::vector<Vec2>& offsets, const std::vector<char>& use,
                           const Vec2& start_offset, const PatternPose* start = nullptr, int iterations = 10);

}  // namespace pm
