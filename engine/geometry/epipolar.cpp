#include "engine/geometry/epipolar.h"

#include <cmath>

namespace pm {

double epipolarResidual(const Mat3& F, const Vec2& xl, const Vec2& xr) {
  return xl.homogeneous().dot(F * xr.homogeneous());
}

EpipolarDistances epipolarDistances(const Mat3& F, const Vec2& xl, const Vec2& xr) {
  const Vec3 line_left = F * xr.homogeneous();                // in the left image
  const Vec3 line_right = F.transpose() * xl.homogeneous();   // in the right image
  const double r = epipolarResidual(F, xl, xr);
  return {std::abs(r) / line_left.head<2>().norm(), std::abs(r) / line_right.head<2>().norm()};
}

void sampsonCorrect(const Mat3& F, Vec2& xl, Vec2& xr, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    const Vec3 Fxr = F * xr.homogeneous();
    const Vec3 Ftxl = F.transpose() * xl.homogeneous();
    const double eps = xl.homogeneous().dot(Fxr);
    // Gradient of eps with respect to (x_L, y_L, x_R, y_R).
    const double denom = Fxr.x() * Fxr.x() + Fxr.y() * Fxr.y() + Ftxl.x() * Ftxl.x() +
                         Ftxl.y() * Ftxl.y();
    if (!(denom > 0)) return;
    const double k = eps / denom;
    xl -= k * Fxr.head<2>();
    xr -= k * Ftxl.head<2>();
  }
}

}  // namespace pm
