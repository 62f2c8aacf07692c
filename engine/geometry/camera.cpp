#include "engine/geometry/camera.h"

#include <cmath>
#include <limits>

namespace pm {
namespace {

struct Coeffs {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
};

Coeffs coeffs(const std::vector<double>& d) {
  Coeffs c;
  double* out[] = {&c.k1, &c.k2, &c.p1, &c.p2, &c.k3, &c.k4, &c.k5, &c.k6};
  for (size_t i = 0; i < d.size() && i < 8; ++i) *out[i] = d[i];
  return c;
}

// Normalized undistorted (x, y) to normalized distorted, OpenCV's model.
Vec2 distortNormalized(const Coeffs& c, const Vec2& p) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial =
      (1 + c.k1 * r2 + c.k2 * r4 + c.k3 * r6) / (1 + c.k4 * r2 + c.k5 * r4 + c.k6 * r6);
  return {x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x),
          y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y};
}

}  // namespace

bool PinholeCamera::hasDistortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Vec2 PinholeCamera::projectIdeal(const Vec3& x) const {
  if (!(x.z() > 0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  const Vec3 p = K * (x / x.z());
  return p.head<2>();
}

Vec2 PinholeCamera::project(const Vec3& x) const {
  if (!(x.z() > 0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec2 n(x.x() / x.z(), x.y() / x.z());
  if (hasDistortion()) n = distortNormalized(coeffs(distortion), n);
  return {K(0, 0) * n.x() + K(0, 1) * n.y() + K(0, 2), K(1, 1) * n.y() + K(1, 2)};
}

Vec3 PinholeCamera::ray(const Vec2& pixel) const {
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), s = K(0, 1);
  const double yd = (pixel.y() - cy) / fy;
  const double xd = (pixel.x() - cx - s * yd) / fx;
  if (!hasDistortion()) return {xd, yd, 1.0};
  // Invert the distortion by Gauss-Newton on the forward model (converges in a few steps for
  // the moderate distortion of machine-vision lenses; OpenCV's fixed-point loop is slower
  // to reach 1e-12).
  const Coeffs c = coeffs(distortion);
  const Vec2 target(xd, yd);
  Vec2 u = target;
  for (int it = 0; it < 20; ++it) {
    const Vec2 r = distortNormalized(c, u) - target;
    if (r.norm() < 1e-15) break;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distortNormalized(c, u + Vec2(h, 0)) - distortNormalized(c, u - Vec2(h, 0))) / (2 * h);
    J.col(1) = (distortNormalized(c, u + Vec2(0, h)) - distortNormalized(c, u - Vec2(0, h))) / (2 * h);
    u -= J.partialPivLu().solve(r);
  }
  return {u.x(), u.y(), 1.0};
}

Vec2 PinholeCamera::undistort(const Vec2& pixel) const {
  if (!hasDistortion()) return pixel;
  return (K * ray(pixel)).head<2>();
}

Points2 PinholeCamera::undistort(const Points2& pixels) const {
  Points2 out(2, pixels.cols());
  for (long i = 0; i < pixels.cols(); ++i) out.col(i) = undistort(Vec2(pixels.col(i)));
  return out;
}

bool PinholeCamera::contains(const Vec2& p, double margin) const {
  return p.allFinite() && p.x() >= -0.5 + margin && p.y() >= -0.5 + margin &&
         p.x() <= width - 0.5 - margin && p.y() <= height - 0.5 - margin;
}

}  // namespace pm
