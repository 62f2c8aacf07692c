#include "engine/tracking/stereo_measurement.h"

#include <limits>

#include "engine/geometry/epipolar.h"

namespace pm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// An ideal pixel back to the image pixel the distorted camera sees.
Vec2 idealToImage(const PinholeCamera& cam, const Vec2& ideal) {
  if (!cam.hasDistortion()) return ideal;
  const Vec3 ray = cam.K.inverse() * Vec3(ideal.x(), ideal.y(), 1.0);
  return cam.project(ray);
}

}  // namespace

Vec2 projectLeft(const StereoRig& rig, const Vec3& X) {
  return rig.left.project(rig.right_to_left.apply(X));
}
Vec2 projectRight(const StereoRig& rig, const Vec3& X) { return rig.right.project(X); }

StereoMeasurement measureStereo(const StereoRig& rig, const Mat3& F, const std::vector<Vec2>& left,
                                const std::vector<Vec2>& right, int sampson_iterations,
                                TriangulationMethod method) {
  const size_t n = left.size();
  StereoMeasurement m;
  m.mf_left = left;
  m.mf_right = right;
  m.mf_3d = Points3::Constant(3, long(n), kNaN);
  for (size_t i = 0; i < n; ++i) {
    if (i >= right.size() || !left[i].allFinite() || !right[i].allFinite()) {
      ++m.failed;
      continue;
    }
    Vec2 xl = rig.left.undistort(left[i]);
    Vec2 xr = rig.right.undistort(right[i]);
    if (sampson_iterations > 0) {
      sampsonCorrect(F, xl, xr, sampson_iterations);
      m.mf_left[i] = idealToImage(rig.left, xl);
      m.mf_right[i] = idealToImage(rig.right, xr);
    }
    auto X = triangulate(rig, xl, xr, method);
    if (X && X->allFinite() && X->z() > 0) {
      m.mf_3d.col(long(i)) = *X;
    } else {
      ++m.failed;
    }
  }
  return m;
}

}  // namespace pm
