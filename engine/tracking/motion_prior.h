#pragma once
// The constant-velocity prior on the fine fit's pose (TrackingOptions::motion_prior, thesis
// 6.4.2's "relatively constant motion of the sled"): the fitted poses of the last frames, each
// with its covariance, extrapolated to the next frame as a Gaussian PosePrior
// (pose_refinement.h). A minimal Kalman predictor: poses are kept, not a velocity state, and
// the correlation between successive posteriors is ignored (which over-states the velocity's
// variance, i.e. errs towards a weaker prior).

#include <deque>
#include <optional>

#include "engine/geometry/pose_refinement.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

class MotionPrior {
 public:
  MotionPrior() = default;
  // `anchor`: the reference cloud's point the prior's translation is about (its centroid).
  MotionPrior(const Vec3& anchor, const MotionPriorOptions& options) : anchor_(anchor), options_(options) {}

  // The prior for a frame `elapsed_s` seconds after the last recorded one; none when disabled,
  // with fewer than two recorded poses, or when elapsed_s is not a positive number.
  std::optional<PosePrior> predict(double elapsed_s) const;

  // A frame's fit, `elapsed_s` after the last recorded one: its pose, the image observations'
  // information (PoseRefinement::information, update coordinates, px^2) and the prior it was
  // fitted with (null: none). A non-finite elapsed_s or a singular information restarts the
  // history at this frame (or leaves it empty).
  void record(double elapsed_s, const RigidTransform& pose, const Matrix6& information, const PosePrior* prior);
  // A frame without a fit: nothing to extrapolate from until two fits are recorded again.
  void reset() { history_.clear(); }
  // MotionPriorOptions::seed_from_arrival: with exactly one pose recorded, the panel's velocity
  // measured before it (m/s, CamR; covariance (m/s)^2) over `span_s` seconds becomes the
  // history's oldest pose: the recorded one moved back by velocity x span_s, span_s earlier,
  // its translation uncertain by covariance x span_s^2 and its rotation by the rate
  // arrival_max_curvature_deg_per_cm x |velocity| over span_s. Returns whether it was added (not when
  // disabled, with another history size, or a non-finite or non-positive input).
  bool seedVelocity(const Vec3& velocity, const Mat3& covariance, double span_s);

  // Per pose direction, the prior's share of the estimate (generalized eigenvalues of the
  // prior's information against prior + measurements, anchor coordinates): 0 = the MFs alone
  // fix it, 1 = the prior alone.
  struct Share {
    double max = 0.0, min = 0.0;
    Eigen::Matrix<double, 6, 1> direction_of_max = Eigen::Matrix<double, 6, 1>::Zero();  // (rad, m), unit
  };
  static Share share(const PosePrior& prior, const RigidTransform& pose, const Matrix6& information);

  size_t size() const { return history_.size(); }

 private:
  struct Sample {
    RigidTransform pose;
    double t_s = 0.0;
    Matrix6 covariance = Matrix6::Zero();  // anchor coordinates (rad, m)
  };
  Vec3 anchor_ = Vec3::Zero();
  MotionPriorOptions options_;
  std::deque<Sample> history_;
  double clock_s_ = 0.0;
};

}  // namespace pm
