#pragma once
// The per-frame tracking controller (thesis Fig. 3.13, 4.4, 5.2-5.4): for one stereo frame,
// LK in both views -> coarse supervision -> Sampson (ideal pixels, twice) -> triangulation ->
// fine supervision -> topology buffers re-populated -> motion (previous -> current).
// MFs are matched by index; their number is constant all run long (supervised mode). With
// options.supervision = false it is plain pyramidal LK with the residual gate: a rejected MF is
// lost (NaN) for the rest of the run.

#include <array>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/arrival_trajectory.h"
#include "engine/tracking/coarse_supervisor.h"
#include "engine/tracking/events.h"
#include "engine/tracking/fine_supervisor.h"
#include "engine/tracking/lk_tracker.h"
#include "engine/tracking/motion_prior.h"
#include "engine/tracking/noise_scaled_options.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

// The MF set at the first tracked frame (the re-initialization result): the "GT frame" of fine
// supervision (5.4.2.2).
struct TrackingStart {
  cv::Mat left, right;                  // grey frames (CV_8UC1, or CV_8UC3 converted)
  std::vector<Vec2> mf_left, mf_right;  // image pixels, click order
  // Optional: the set-up's init frames, MFs and cloud (InitializationData), the rigid model of
  // fine supervision when options.fine.setup_reference (empty: the start frame is the model).
  cv::Mat setup_left, setup_right;
  std::vector<Vec2> setup_mf_left, setup_mf_right;
  Points3 setup_cloud;
  // Optional (empty = all measured): MFs the re-initialization did not see in that view but
  // placed by its rigid motion (ReinitializationResult::predicted_left/right). They do not
  // steer the start frame's fine-supervision fit; the model re-projects them instead.
  std::vector<bool> predicted_left, predicted_right;
  // Optional (default: not valid): object detection's arrival trajectory at the detection frame
  // (ArrivalDecision::approach), whose velocity seeds the motion prior
  // (MotionPriorOptions::seed_from_arrival).
  ClosestApproach arrival;
};

struct TrackedFrame {
  std::vector<Vec2> mf_left, mf_right;  // image pixels, click order (NaN = lost, plain LK only)
  Points3 mf_3d;                        // CamR, metres
  RigidTransform motion;                // previous -> current frame (identity when unknown)
  RigidTransform pose;                  // reference frame -> current frame
  bool motion_valid = false;
  std::vector<SupervisionEvent> events;
  int lk_lost_left = 0, lk_lost_right = 0;  // MFs LK lost or the residual gate rejected
  std::string fine_path;                // FineOutcome::path, empty without supervision
  int lostCount() const;                // MFs with no position in a view (plain LK)
};

class TrackingController {
 public:
  // Fails on an MF count < 3, mismatched left/right counts, frames of the wrong size for the rig,
  // or MFs that cannot be triangulated.
  static Expected<TrackingController> create(const StereoRig& rig, const TrackingStart& start,
                                             const TrackingOptions& options = {});

  // One stereo frame. Fails (and leaves the state untouched) on an empty or wrong-size frame.
  Expected<TrackedFrame> track(const cv::Mat& left, const cv::Mat& right) { return track(left, right, 1.0); }
  // The same, with the time since the last tracked frame in units of the last motion's interval
  // (the previous inter-frame motion predicts the MFs scaled by it: 2 after a dropped or a
  // repeated frame, 0.5 on the frame after that; 1 for a steady frame rate).
  Expected<TrackedFrame> track(const cv::Mat& left, const cv::Mat& right, double motion_steps) {
    return track(left, right, motion_steps, std::numeric_limits<double>::quiet_NaN());
  }
  // The same, with the seconds since the last tracked frame, which the motion prior needs
  // (TrackingOptions::motion_prior; NaN = unknown: no prior on this frame, and its history
  // restarts here).
  Expected<TrackedFrame> track(const cv::Mat& left, const cv::Mat& right, double motion_steps, double elapsed_s);

  const TrackedFrame& last() const { return last_; }
  // The options in use: the given ones, adapted to the start frames' noise (options.noise).
  const TrackingOptions& options() const { return options_; }
  // The start frames' measured noise and the scaling it set (all 1 / 0 without options.noise.measure).
  const NoiseScaling& noise() const { return noise_; }
  int mfCount() const { return int(last_.mf_left.size()); }
  const FineReference& reference() const { return reference_; }

 private:
  TrackingController() = default;
  Expected<cv::Mat> checkFrame(const cv::Mat& image, const PinholeCamera& cam, const char* which) const;
  // options.reference: every MF of both views registered against its reference window, from
  // the coarse supervision's position (reference_registration.h).
  // Returns, per view and MF, whether the position was corrected by (so matched) its reference.
  std::array<std::vector<bool>, 2> correctAgainstReference(const cv::Mat& left, const cv::Mat& right,
                                                           CoarseOutcome& coarse,
                                                           std::vector<SupervisionEvent>& events) const;

  StereoRig rig_;
  Mat3 F_ = Mat3::Identity();
  TrackingOptions options_;
  NoiseScaling noise_;  // options.noise: measured on the start frames
  FineReference reference_;
  FramePyramid pyramid_[2];
  TopologyBuffers topology_[2];
  TrackedFrame last_;
  Points3 start_cloud_;  // the first frame's MFs: TrackedFrame::pose is relative to it
  MotionPrior motion_prior_;  // the fitted poses of the last frames (options.motion_prior)
  // MFs whose reference window is the start frame's (ReferenceRegistrationOptions::start_appearance):
  // the start frames and the supervised start MFs per view.
  std::vector<bool> start_appearance_;
  cv::Mat start_image_[2];
  std::vector<Vec2> start_mf_[2];
};

}  // namespace pm
