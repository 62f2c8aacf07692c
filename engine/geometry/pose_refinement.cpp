#include "engine/geometry/pose_refinement.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>



namespace pm {
namespace {

// The pose after a small update: rotation vector w (left-multiplied), translation dt.
RigidTransform updated(const RigidTransform& p, const Eigen::Matrix<double, 6, 1>& d) {
  const Vec3 w = d.head<3>();
  const double a = w.norm();
  const Mat3 dR = a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Mat3::Identity();
  return {dR * p.R, dR * p.t + d.tail<3>()};
}

Eigen::Vector4d residual(const StereoRig& rig, const RigidTransform& p, const Vec3& X,
                         const Vec2& l, const Vec2& r) {
  const Vec3 Y = p.apply(X);
  Eigen::Vector4d e;
  e.head<2>() = rig.left.project(rig.right_to_left.apply(Y)) - l;
  e.tail<2>() = rig.right.project(Y) - r;
  return e;
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace

PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const std::vector<int>& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& o) {
  RigidTransform pose = initial;
  std::vector<int> idx;
  for (int k : used)
    if (finite(mf_left[size_t(k)]) && finite(mf_right[size_t(k)])) idx.push_back(k);
  if (idx.size() >= 3) {
    for (int it = 0; it < o.max_iterations; ++it) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      for (int k : idx) {
        const Vec3 X = reference.col(k);
        const Eigen::Vector4d e = residual(rig, pose, X, mf_left[size_t(k)], mf_right[size_t(k)]);
        // Numeric Jacobian: the projections include the lens distortion.
        Eigen::Matrix<double, 4, 6> J;
        for (int j = 0; j < 6; ++j) {
          Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
          const double h = j < 3 ? 1e-6 : 1e-6 * 3.0;  // radians / metres at ~3 m
          d[j] = h;
          J.col(j) = (residual(rig, updated(pose, d), X, mf_left[size_t(k)], mf_right[size_t(k)]) - e) / h;
        }
        for (int v = 0; v < 2; ++v) {  // Huber weight per view's 2D residual
          const double n = e.segment<2>(2 * v).norm();
          const double w = n <= o.huber_px ? 1.0 : o.huber_px / n;
          H += w * J.middleRows<2>(2 * v).transpose() * J.middleRows<2>(2 * v);
          g += w * J.middleRows<2>(2 * v).transpose() * e.segment<2>(2 * v);
        }
      }
      const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(-g);
      if (!step.allFinite()) break;
      pose = updated(pose, step);
      if (step.norm() < o.step_epsilon) break;
    }
  }
  PoseRefinement out{pose, std::vector<double>(size_t(reference.cols()), 0.0), 0.0};
  for (long k = 0; k < reference.cols(); ++k) {
    if (!finite(mf_left[size_t(k)]) || !finite(mf_right[size_t(k)])) {
      out.residual_px[size_t(k)] = std::numeric_limits<double>::infinity();
      continue;
    }
    const Eigen::Vector4d e = residual(rig, pose, reference.col(k), mf_left[size_t(k)], mf_right[size_t(k)]);
    out.residual_px[size_t(k)] = std::max(e.head<2>().norm(), e.tail<2>().norm());
  }
  double s = 0.0;
  for (int k : idx) s += std::pow(out.residual_px[size_t(k)], 2);
  out.rms_px = idx.empty() ? 0.0 : std::sqrt(s / double(idx.size()));
  return out;
}

}  // namespace pm
