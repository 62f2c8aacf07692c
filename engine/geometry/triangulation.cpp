#include "engine/geometry/triangulation.h"

#include <cmath>
#include <string>

#include <Eigen/SVD>

namespace pm {
namespace {

Status checkPixels(const Vec2& xl, const Vec2& xr) {
  if (!xl.allFinite() || !xr.allFinite())
    return makeError("triangulation: non-finite pixel coordinates");
  return {};
}

Status checkInFront(const StereoRig& rig, const Vec3& X) {
  if (!X.allFinite()) return makeError("triangulation: point at infinity (parallel rays)");
  const double z_left = rig.right_to_left.apply(X).z();
  if (X.z() <= 0 || z_left <= 0)
    return makeError("triangulation: point behind a camera (z_R = " + std::to_string(X.z()) +
                     " m, z_L = " + std::to_string(z_left) + " m)");
  return {};
}

}  // namespace

Expected<Vec3> triangulateLinear(const StereoRig& rig, const Vec2& xl, const Vec2& xr) {
  if (auto s = checkPixels(xl, xr); !s) return s.error();
  const Mat34 PL = rig.projectionLeft();
  const Mat34 PR = rig.projectionRight();
  Eigen::Matrix4d A;
  A.row(0) = xl.x() * PL.row(2) - PL.row(0);
  A.row(1) = xl.y() * PL.row(2) - PL.row(1);
  A.row(2) = xr.x() * PR.row(2) - PR.row(0);
  A.row(3) = xr.y() * PR.row(2) - PR.row(1);
  // Row scaling does not change the solution but keeps the SVD well conditioned.
  for (int i = 0; i < 4; ++i) A.row(i).normalize();
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h.w()) < 1e-12 * h.head<3>().norm())
    return makeError("triangulation: point at infinity (parallel rays)");
  const Vec3 X = h.head<3>() / h.w();
  if (auto s = checkInFront(rig, X); !s) return s.error();
  return X;
}

Expected<Vec3> triangulateMidPoint(const StereoRig& rig, const Vec2& xl, const Vec2& xr) {
  if (auto s = checkPixels(xl, xr); !s) return s.error();
  // Rays in CamR: from the origin along d_r, from the CamL centre along d_l.
  const Vec3 c_l = rig.leftCentre();
  const Vec3 d_r = (rig.right.K.inverse() * xr.homogeneous()).normalized();
  const Vec3 d_l = (rig.right_to_left.R.transpose() * (rig.left.K.inverse() * xl.homogeneous()))
                       .normalized();
  // Minimize |s d_r - (c_l + u d_l)|: the normal equations of the two ray parameters.
  const Vec3 w = -c_l;
  const double b = d_r.dot(d_l);
  const double denom = 1.0 - b * b;
  if (denom < 1e-14) return makeError("triangulation: point at infinity (parallel rays)");
  const double dr_w = d_r.dot(w), dl_w = d_l.dot(w);
  const double s = (-dr_w + b * dl_w) / denom;
  const double u = (b * -dr_w + dl_w) / denom;
  // s is the distance along the CamR ray, u along the CamL ray: both must be positive.
  const Vec3 X = 0.5 * (s * d_r + (c_l + u * d_l));
  if (auto st = checkInFront(rig, X); !st) return st.error();
  if (s <= 0 || u <= 0) return makeError("triangulation: rays meet behind a camera");
  return X;
}

Expected<Vec3> triangulate(const StereoRig& rig, const Vec2& xl, const Vec2& xr,
                           TriangulationMethod method) {
  return method == TriangulationMethod::Linear ? triangulateLinear(rig, xl, xr)
                                               : triangulateMidPoint(rig, xl, xr);
}

BackProjectionError backProjectionError(const StereoRig& rig, const Vec3& X, const Vec2& xl,
                                        const Vec2& xr) {
  return {(rig.left.projectIdeal(rig.right_to_left.apply(X)) - xl).norm(),
          (rig.right.projectIdeal(X) - xr).norm()};
}

}  // namespace pm
