#include "engine/geometry/stereo_rig.h"

#include <algorithm>
#include <cmath>

namespace pm {

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

double rotationAngle(const Mat3& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

Mat34 StereoRig::projectionLeft() const {
  Mat34 Rt;
  Rt << right_to_left.R, right_to_left.t;
  return left.K * Rt;
}

Mat34 StereoRig::projectionRight() const {
  Mat34 P = Mat34::Zero();
  P.leftCols<3>() = right.K;
  return P;
}

Mat3 StereoRig::essential() const { return skew(right_to_left.t) * right_to_left.R; }

Mat3 StereoRig::fundamental() const {
  return left.K.inverse().transpose() * essential() * right.K.inverse();
}

}  // namespace pm
