#pragma once
// The stereo sensor. CamR is the world frame (thesis 3.4): X_L = R_LR * X_R + t_LR.
// F is computed from the calibration, never estimated from matches:
//   F = K_L^-T * E * K_R^-1 with E = [t_LR]x * R_LR, so that x_L^T F x_R = 0
// for ideal (undistorted) homogeneous pixels.

#include <string>

#include "engine/geometry/camera.h"

namespace pm {

struct StereoRig {
  std::string name;
  PinholeCamera left;
  PinholeCamera right;
  RigidTransform right_to_left;  // R_LR, t_LR (metres)

  Mat34 projectionLeft() const;   // K_L [R_LR | t_LR]
  Mat34 projectionRight() const;  // K_R [I | 0]
  Mat3 essential() const;
  Mat3 fundamental() const;
  double baseline() const { return right_to_left.t.norm(); }
  // Centre of CamL expressed in CamR.
  Vec3 leftCentre() const { return -right_to_left.R.transpose() * right_to_left.t; }
};

Mat3 skew(const Vec3& v);

}  // namespace pm
