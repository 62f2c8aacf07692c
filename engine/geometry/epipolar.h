#pragma once
// Epipolar measures and Sampson's first-order correction (thesis 4.5.2, 5.4.2.1;
// Hartley & Zisserman 12.4). All pixels are ideal (undistorted); F is x_L^T F x_R = 0.

#include "engine/geometry/types.h"

namespace pm {

// x_L^T F x_R with homogeneous (x, y, 1) pixels.
double epipolarResidual(const Mat3& F, const Vec2& x_left, const Vec2& x_right);

struct EpipolarDistances {
  double left_px = 0.0;   // x_L to the line F x_R in the left image
  double right_px = 0.0;  // x_R to the line F^T x_L in the right image
};
EpipolarDistances epipolarDistances(const Mat3& F, const Vec2& x_left, const Vec2& x_right);

// One or more first-order Sampson steps, moving both points onto the epipolar variety.
// The thesis applies it twice (5.4.2.1): the residual falls roughly quadratically.
void sampsonCorrect(const Mat3& F, Vec2& x_left, Vec2& x_right, int iterations = 2);

}  // namespace pm
