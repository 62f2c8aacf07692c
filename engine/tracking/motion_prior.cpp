#include "engine/tracking/motion_prior.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "engine/geometry/rigid_motion.h"

namespace pm {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The observations' information in anchor coordinates, per (rad, m)^2: H_e = B^-T H B^-1 / s^2.
Matrix6 anchorInformation(const Matrix6& information, const RigidTransform& pose, const Vec3& anchor,
                          double sigma_px) {
  const Matrix6 Binv = anchorJacobian(pose, anchor).inverse();
  return Binv.transpose() * information * Binv / (sigma_px * sigma_px);
}

}  // namespace

std::optional<PosePrior> MotionPrior::predict(double elapsed_s) const {
  if (!options_.enabled || history_.size() < 2 || !(elapsed_s > 0.0) || !std::isfinite(elapsed_s))
    return std::nullopt;
  const Sample& a = history_.back();
  const Sample& b = history_[history_.size() - 1 - std::min(history_.size() - 1, size_t(std::max(1, options_.velocity_frames)))];
  const double baseline = a.t_s - b.t_s;
  if (!(baseline > 0.0)) return std::nullopt;
  const double s = elapsed_s / baseline;
  PosePrior p;
  p.anchor = anchor_;
  p.predicted = scaledMotion(a.pose * b.pose.inverse(), s) * a.pose;
  // Extrapolation x = a + s (a - b): the poses' covariances carried, plus the process noise.
  Matrix6 cov = (1 + s) * (1 + s) * a.covariance + s * s * b.covariance;
  const Vec3 v = a.pose.apply(anchor_) - b.pose.apply(anchor_);
  const double along = options_.along_sigma_mm_per_s * 1e-3 * elapsed_s;
  const double across = options_.across_sigma_mm_per_s * 1e-3 * elapsed_s;
  const double rot = options_.rotation_sigma_deg_per_s * kDeg * elapsed_s;
  Mat3 q = across * across * Mat3::Identity();
  if (v.norm() > 0.0) q += (along * along - across * across) * (v / v.norm()) * (v / v.norm()).transpose();
  cov.block<3, 3>(0, 0) += rot * rot * Mat3::Identity();
  cov.block<3, 3>(3, 3) += q;
  const Eigen::LDLT<Matrix6> ldlt(cov);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
  p.information = options_.image_sigma_px * options_.image_sigma_px * ldlt.solve(Matrix6::Identity());
  if (!p.information.allFinite()) return std::nullopt;
  return p;
}

void MotionPrior::record(double elapsed_s, const RigidTransform& pose, const Matrix6& information,
                         const PosePrior* prior) {
  if (!std::isfinite(elapsed_s) || elapsed_s <= 0.0) history_.clear();
  else clock_s_ += elapsed_s;
  Matrix6 h = anchorInformation(information, pose, anchor_, options_.image_sigma_px);
  if (prior) h += prior->information / (options_.image_sigma_px * options_.image_sigma_px);
  const Eigen::LDLT<Matrix6> ldlt(h);
  const Matrix6 cov = ldlt.solve(Matrix6::Identity());
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !cov.allFinite() || h.isZero(0.0)) {
    history_.clear();
    return;
  }
  history_.push_back({pose, clock_s_, cov});
  while (history_.size() > size_t(std::max(1, options_.velocity_frames)) + 1) history_.pop_front();
}

bool MotionPrior::seedVelocity(const Vec3& velocity, const Mat3& covariance, double span_s) {
  if (!options_.enabled || !options_.seed_from_arrival || history_.size() != 1 || !(span_s > 0.0) ||
      !std::isfinite(span_s) || !velocity.allFinite() || !covariance.allFinite())
    return false;
  const Sample& a = history_.back();
  Sample b;
  b.pose = {a.pose.R, a.pose.t - velocity * span_s};  // a translation: the anchor moves by the same
  b.t_s = a.t_s - span_s;
  // The extrapolation a + s (a - b) adds s^2 cov_b to (1 + s)^2 cov_a: with cov_b the velocity's
  // alone (a's own error is in cov_a) that is elapsed^2 x the velocity's covariance, and the
  // rotation the rate's. (The pose part is over-stated by (1 + s)^2 against 1, as the class does.)
  const double rot = options_.arrival_max_curvature_deg_per_cm * kDeg * velocity.norm() * 100.0 * span_s;
  b.covariance.block<3, 3>(0, 0) = rot * rot * Mat3::Identity();
  b.covariance.block<3, 3>(3, 3) = covariance * span_s * span_s;
  history_.push_front(b);
  return true;
}

MotionPrior::Share MotionPrior::share(const PosePrior& prior, const RigidTransform& pose, const Matrix6& information) {
  const Matrix6 h = anchorInformation(information, pose, prior.anchor, 1.0);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix6> es(prior.information, h + prior.information);
  Share out;
  if (es.info() != Eigen::Success) return out;
  out.min = es.eigenvalues()(0);
  out.max = es.eigenvalues()(5);
  out.direction_of_max = es.eigenvectors().col(5).normalized();
  return out;
}

}  // namespace pm
