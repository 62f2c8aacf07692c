#pragma once
// Two-view triangulation (thesis 5.3; Hartley & Zisserman 12.2): linear DLT by SVD and the
// mid-point of the common perpendicular. Inputs are ideal (undistorted) pixels, output in CamR.

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"

namespace pm {

enum class TriangulationMethod { Linear, MidPoint };

Expected<Vec3> triangulateLinear(const StereoRig& rig, const Vec2& x_left, const Vec2& x_right);
Expected<Vec3> triangulateMidPoint(const StereoRig& rig, const Vec2& x_left, const Vec2& x_right);
Expected<Vec3> triangulate(const StereoRig& rig, const Vec2& x_left, const Vec2& x_right,
                           TriangulationMethod method);

struct BackProjectionError {
  double left_px = 0.0;
  double right_px = 0.0;
};
// Distance between the ideal projections of X (CamR) and the given ideal pixels.
BackProjectionError backProjectionError(const StereoRig& rig, const Vec3& X, const Vec2& x_left,
                                        const Vec2& x_right);

}  // namespace pm
