#pragma once
// The closest approach of an arriving panel to its init pose, predicted from the MF offsets that
// object detection's arrival rule measures (ObjectDetector::measureOffset) over the frames the
// part has been present. Frame-rate free: the offsets are modelled in time, not in frames.
//
// Model (per view): the offset of MF i, at init position x_i, is
//   offset_i(t) = a + b t + A (x_i - x_mean).
// The panel crosses the detection window (a few centimetres of conveyor) at a steady velocity, so
// its image offset is linear in time (a, b); a panel turned or shifted in depth from its init
// pose shows the MF pattern foreshortened and scaled, an affine change of the MF positions that
// stays constant during a translation (A; 12 deg of yaw spreads the MFs by +-7 px). The
// acceptance measures the worst MF ("every MF within 10 px in both views"), so the prediction is
// W(t) = max over views and all MFs (hidden ones included) of |offset_i(t)|: a maximum of convex
// functions of t, hence convex, whose minimizer t* is the closest approach. The fit is least
// squares with robust rejection (an MF matched to a look-alike corner does not follow the model).

#include <vector>

#include "engine/geometry/types.h"
#include "engine/tracking/mf_pattern_pose.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct ClosestApproach {
  bool valid = false;     // both views have a measured velocity
  double t = 0.0;         // s, predicted time of the smallest worst-MF offset
  double t_sigma = 0.0;   // s, its standard error (least-squares prediction error / speed)
  double worst_px = 0.0;  // predicted worst-MF offset at t
  double now_px = 0.0;    // predicted worst-MF offset at the time asked for
  double sigma_px[2] = {0.0, 0.0};  // robust residual scale per view
  int frames = 0;         // frames fitted
  // Per view (valid only): the velocity b of the MF pattern's centre (px/s), its standard error
  // per axis (px/s, sigma * sqrt((N^-1)_bb), the same for both axes), and the time from the
  // first fitted frame to the latest (s). MotionPriorOptions::seed_from_arrival turns them into
  // the panel's velocity (arrival_velocity.h).
  Vec2 velocity_px_s[2] = {Vec2::Zero(), Vec2::Zero()};
  double velocity_se_px_s[2] = {0.0, 0.0};
  double span_s = 0.0;
};

// Whether the frame at time t (the station's frame period `period`, s) is the one to fire in: the
// predicted minimum is nearer to it than to the next frame (or has passed), and the prediction is
// precise to max_sigma_periods of a period, or the minimum has passed by passed_sigmas standard
// errors (a prediction that stays imprecise, e.g. once the panel has left the window).
bool atClosestApproach(const ClosestApproach& a, double t, double period, const ArrivalTrajectoryOptions& o);

// One frame's per-view consensus (the affine MF motion most matched MFs agree with).
struct FrameConsensus {
  bool ok = false;        // both views have a consensus
  int inliers[2] = {0, 0};
  bool rigid[2] = {false, false};  // the view's consensus is the rigid motion (mf_pattern_pose.h)
  double worst_px = 0.0;  // max over views and all MFs of the consensus offset |a + A u_i|
};

class ArrivalTrajectory {
 public:
  // The MFs' init positions per view (InitializationData::mf_left / mf_right); with the views' MF
  // patterns (cameras and 3D MFs) the per-frame consensus may be rigid
  // (ArrivalTrajectoryOptions::rigid_consensus).
  ArrivalTrajectory(std::vector<Vec2> init_left, std::vector<Vec2> init_right,
                    ArrivalTrajectoryOptions options = {}, PatternView pattern_left = {},
                    PatternView pattern_right = {});
  // One present frame at time t (s): per view, each MF's measured offset (px) and whether it was
  // matched (unmatched MFs carry no information this frame). Only the MFs of the frame's consensus
  // are kept for the fit.
  FrameConsensus add(double t, const std::vector<Vec2>& offsets_left, const std::vector<char>& matched_left,
           const std::vector<Vec2>& offsets_right, const std::vector<char>& matched_right);
  // The fit of the frames so far; now_px is evaluated at t_now.
  ClosestApproach predict(double t_now) const;
  int frames() const { return int(frames_.size()); }

 private:
  struct Frame {
    double t;
    std::vector<Vec2> offsets[2];
    std::vector<char> matched[2];
    std::vector<Vec2> predicted[2];  // the consensus motion's offset of every MF (empty: none)
    bool rigid[2] = {false, false};
  };
  std::vector<Vec2> u_[2];  // the MFs' init positions relative to their mean, per view
  PatternView pattern_[2];
  PatternPose last_pose_[2];  // the latest rigid consensus per view (a start for the next frame's)
  ArrivalTrajectoryOptions options_;
  std::vector<Frame> frames_;
};

}  // namespace pm
