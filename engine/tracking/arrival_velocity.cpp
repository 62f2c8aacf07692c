#include "engine/tracking/arrival_velocity.h"

#include <cmath>

#include <Eigen/Dense>

#include "engine/tracking/stereo_measurement.h"

namespace pm {

ArrivalVelocity arrivalVelocity(const StereoRig& rig, const Points3& cloud, const ClosestApproach& approach) {
  ArrivalVelocity out;
  if (!approach.valid || !(approach.span_s > 0.0)) return out;
  for (int v = 0; v < 2; ++v)
    if (!(approach.velocity_se_px_s[v] > 0.0) || !approach.velocity_px_s[v].allFinite()) return out;
  Eigen::Vector4d b, w;
  b << approach.velocity_px_s[0], approach.velocity_px_s[1];
  for (int v = 0; v < 2; ++v) w.segment<2>(2 * v).setConstant(1.0 / std::pow(approach.velocity_se_px_s[v], 2));
  // The fitted b is the mean velocity over the fitted frames, that of the panel at about the
  // middle of the span: the Jacobians are taken there, the cloud moved back by the velocity
  // solved at the end. (At the end, the door's 2.2 mm/s depth rate over a 4 s span came out
  // 0.28 mm/s low, test_motion_prior.)
  Vec3 shift = Vec3::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    // Mean projection Jacobians (px per metre), central differences of 0.1 mm: the projection's
    // curvature over 0.1 mm at 3 m is far below the fits' ~0.05 px/s standard errors.
    Eigen::Matrix<double, 4, 3> J = Eigen::Matrix<double, 4, 3>::Zero();
    int used = 0;
    const double h = 1e-4;
    for (long i = 0; i < cloud.cols(); ++i) {
      const Vec3 X = cloud.col(i) + shift;
      if (!X.allFinite()) continue;
      for (int k = 0; k < 3; ++k) {
        const Vec3 d = Vec3::Unit(k) * h;
        J.block<2, 1>(0, k) += (projectLeft(rig, X + d) - projectLeft(rig, X - d)) / (2.0 * h);
        J.block<2, 1>(2, k) += (projectRight(rig, X + d) - projectRight(rig, X - d)) / (2.0 * h);
      }
      ++used;
    }
    if (used == 0 || !J.allFinite()) return out;
    J /= double(used);
    const Mat3 N = J.transpose() * w.asDiagonal() * J;
    const Eigen::LDLT<Mat3> ldlt(N);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0.0) return out;
    out.velocity = ldlt.solve(J.transpose() * w.asDiagonal() * b);
    out.covariance = ldlt.solve(Mat3::Identity());
    if (!out.velocity.allFinite()) return out;
    shift = -0.5 * approach.span_s * out.velocity;
  }
  out.span_s = approach.span_s;
  out.valid = out.velocity.allFinite() && out.covariance.allFinite();
  return out;
}

}  // namespace pm
