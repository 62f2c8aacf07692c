#pragma once
// From tracked MF pairs (image pixels, matched by MF index) to Sampson-corrected pairs and their
// 3D points (thesis 5.2, 5.4.2.1): undistort to ideal pixels, Sampson's correction (twice),
// triangulate (linear or mid-point), map the corrected ideal pixels back to image pixels.

#include <vector>

#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/triangulation.h"

namespace pm {

struct StereoMeasurement {
  std::vector<Vec2> mf_left, mf_right;  // corrected, image pixels (NaN where an input was NaN)
  Points3 mf_3d;                        // CamR, metres (NaN columns where triangulation failed)
  int failed = 0;                       // MFs that could not be triangulated
};

// `sampson_iterations` = 0 skips the correction (plain LK mode).
StereoMeasurement measureStereo(const StereoRig& rig, const Mat3& F, const std::vector<Vec2>& left,
                                const std::vector<Vec2>& right, int sampson_iterations,
                                TriangulationMethod method);

// Image pixels of a CamR point in each view.
Vec2 projectLeft(const StereoRig& rig, const Vec3& X);
Vec2 projectRight(const StereoRig& rig, const Vec3& X);

}  // namespace pm
