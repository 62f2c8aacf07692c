#include "engine/tracking/track_pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "engine/tracking/object_detector.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/start_noise_estimate.h"
#include "engine/tracking/tracking_controller.h"

namespace pm {
namespace {

// A tracked frame's MFs, motion and events into its frame result (events appended).
void takeTracked(TrackFrameResult& f, const TrackedFrame& tr) {
  f.mf_left = tr.mf_left;
  f.mf_right = tr.mf_right;
  f.mf_3d = tr.mf_3d;
  f.motion = tr.motion;
  f.motion_valid = tr.motion_valid;
  f.pose = tr.pose;
  f.events.insert(f.events.end(), tr.events.begin(), tr.events.end());
}

// Whether two frames hold exactly the same pixels. Two exposures of a real sensor never do (its
// noise differs), so an identical pair is one exposure delivered twice (docs/dataset.md: "a
// repeated frame has its predecessor's pixels").
bool samePixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || a.empty()) return false;
  return cv::norm(a, b, cv::NORM_INF) == 0.0;  // no per-frame difference mask allocated
}

}  // namespace

Expected<TrackResult> runTrackPipeline(const Dataset& ds, const InitializationData& init,
                                       const TrackPipelineOptions& options, const FrameSink& sink) {
  if (init.mfCount() < 3)
    return makeError("track: panel type '" + init.panel_type + "' has " +
                     std::to_string(init.mfCount()) + " MFs, at least 3 are needed");
  const PinholeCamera& cam = ds.sspme.left;
  if (init.init_left.cols != cam.width || init.init_left.rows != cam.height)
    return makeError("track: panel type '" + init.panel_type + "' was set up on " +
                     std::to_string(init.init_left.cols) + "x" + std::to_string(init.init_left.rows) +
                     " images, dataset '" + ds.dir + "' has " + std::to_string(cam.width) + "x" +
                     std::to_string(cam.height) + " (calib/sspme.yml)");
  auto created = ObjectDetector::create(init, options.detection);
  if (!created) return makeError("track: " + created.message());
  ArrivalDetector detector(std::move(*created), ds.sspme);

  TrackResult result;
  result.dataset = ds.dir;
  result.panel_type = init.panel_type;
  result.supervision = options.tracking.supervision;
  result.mf_count = init.mfCount();
  std::optional<TrackingController> controller;
  // The tracking options of this run: the start noise may be measured for this panel type.
  TrackingOptions tracking = options.tracking;
  bool start_noise_measured = false;
  struct HeldFrame {
    int index;
    cv::Mat left, right;
    double t = 0.0;
  };
  std::optional<HeldFrame> previous;  // the last frame the detector processed (see below)
  // The last frame pair loaded, for recognizing a repeated delivery of it.
  std::optional<HeldFrame> last_loaded;
  // Capture times of the tracker's last two frames: its last motion spans their interval, and a
  // frame after a gap (a dropped frame, a skipped repeat) is predicted by that motion scaled to
  // the time since (TrackingController::track's motion_steps).
  double tracked_t = std::numeric_limits<double>::quiet_NaN(), motion_interval = tracked_t;

  for (const FrameEntry& entry : ds.frames) {
    TrackFrameResult f;
    f.index = entry.index;
    f.t = entry.t;
    f.state = controller ? kStateTracking : kStateWaiting;
    auto left = ds.loadFrame(entry.index, View::Left);
    auto right = ds.loadFrame(entry.index, View::Right);
    // A repeated delivery of the last frame pair: the panel is where that frame showed it, so the
    // frame keeps its MFs with an identity motion, and neither the detector nor the tracker sees
    // it. Tracking it would make the tracker's previous inter-frame motion the identity, while
    // the next frame shows two periods of conveyor travel (door-all seeds 12, 13: 22 px; LK lost
    // the panel from the previous-motion prediction and never recovered).
    const bool repeated = left && right && last_loaded && !result.frames.empty() &&
                          (controller || !options.start_frame) &&
                          result.frames.back().index == last_loaded->index &&
                          result.frames.back().state != kStateSkipped && samePixels(*left, last_loaded->left) &&
                          samePixels(*right, last_loaded->right);
    if (left && right) last_loaded = HeldFrame{entry.index, *left, *right, entry.t};
    if (repeated) {
      const TrackFrameResult& p = result.frames.back();
      f.state = p.state == kStateWaiting ? kStateWaiting : kStateTracking;
      if (f.state == kStateTracking) {
        f.mf_left = p.mf_left;
        f.mf_right = p.mf_right;
        f.mf_3d = p.mf_3d;
        f.motion = RigidTransform{};
        f.motion_valid = true;
        f.pose = p.pose;
      }
      f.note = "repeated frame: the pixels of frame " + std::to_string(p.index);
      f.events.push_back({"frame_repeated", View::Left, -1, f.note});
    } else if (!left || !right) {
      f.state = kStateSkipped;
      f.note = !left ? left.message() : right.message();
      f.events.push_back({"frame_skipped", !left ? View::Left : View::Right, -1, f.note});
    } else if (!controller && options.start_frame && entry.index < *options.start_frame) {
      // waiting for the forced start frame (which may look back to this one)
      previous = HeldFrame{entry.index, *left, *right, entry.t};
    } else if (!controller) {
      Expected<ArrivalDecision> det = ArrivalDecision{};
      if (options.start_frame) {
        det->reason = DetectionReason::Localized;
        f.events.push_back({"detection_bypassed", View::Left, -1,
                            "re-initialization forced at frame " + std::to_string(entry.index)});
      } else {
        det = detector.process(*left, *right, entry.t);
        // Every detection check is an event: the per-MF similarities and thresholds per view,
        // and the measured panel offset when the arrival rule was consulted.
        if (det) {
          for (View v : {View::Left, View::Right})
            if (det->signatures.camera(v).processed)
              f.events.push_back({"detection_check", v, -1, describeDetection(det->signatures.camera(v))});
          if (det->measured) f.events.push_back({"detection_offset", View::Left, -1, describeArrival(*det)});
        }
      }
      if (!det) {
        f.state = kStateSkipped;
        f.note = det.message();
        f.events.push_back({"frame_skipped", View::Left, -1, f.note});
      } else if (det->detected()) {
        if (!options.start_frame)
          f.events.push_back({"detection", View::Left, -1,
                              std::string(det->reason == DetectionReason::Arrived
                                              ? "arrived: offset passed its minimum, "
                                              : "localized: ") +
                                  "confidence L " + std::to_string(det->signatures.left.confidence) +
                                  ", R " + std::to_string(det->signatures.right.confidence)});
        const ReinitializationOptions& ro = options.reinitialization;
        auto re = reinitialize(init, ds.sspme, *left, *right, ro);
        // FineSupervisionOptions::start_fusion_noise_from_setup: this panel type's start noise,
        // from the offset its set-up stored (measured here for a folder written before that).
        FineSupervisionOptions& fo = tracking.fine;
        if (!start_noise_measured && tracking.supervision && fo.setup_reference && fo.start_fusion &&
            fo.start_fusion_noise_from_setup) {
          start_noise_measured = true;
          f.events.push_back(applyStartNoiseFromSetup(init, ds.sspme, ro, fo));
        }
        auto start = [&](const cv::Mat& l, const cv::Mat& r, const ReinitializationResult& x) {
          TrackingStart s{l, r, x.mf_left, x.mf_right, init.init_left, init.init_right, init.mf_left,
                          init.mf_right, init.mf_3d};
          s.arrival = det->approach;  // MotionPriorOptions::seed_from_arrival
          if (options.reinitialization.start_fit_measured_only) {
            s.predicted_left = x.predicted_left;
            s.predicted_right = x.predicted_right;
          }
          return TrackingController::create(ds.sspme, s, tracking);
        };
        // A pose the MFs seen by both views do not pin down (occluders, ReinitializationOptions::
        // max_stereo_pose_sigma_px): re-initialize on the previous frame too, where the arriving
        // panel was already in view, and when that pose is better determined track from it to
        // this frame (the tracker's supervision then handles this frame's hidden MFs).
        std::optional<TrackedFrame> via_previous;
        if (re && ro.previous_frame_fallback && previous &&
            !(re->stereo_pose_sigma_px <= ro.max_stereo_pose_sigma_px)) {
          auto rp = reinitialize(init, ds.sspme, previous->left, previous->right, ro);
          std::ostringstream why;
          why << "frame " << entry.index << ": pose fixed to " << re->stereo_pose_sigma_px
              << " px by the MFs seen in both views; frame " << previous->index << ": "
              << (rp ? std::to_string(rp->stereo_pose_sigma_px) + " px" : rp.message());
          if (rp && rp->stereo_pose_sigma_px < re->stereo_pose_sigma_px) {
            auto c = start(previous->left, previous->right, *rp);
            Expected<TrackedFrame> tr = c ? c->track(*left, *right, 1.0, entry.t - previous->t) : Expected<TrackedFrame>(c.error());
            // The tracked MFs must agree with what this frame verified itself, its MFs matched in
            // both views, within the coarse supervision's +-2 px (5.4.1): a first tracked frame
            // has no previous motion to fall back on, and LK can lose the panel there. With fewer
            // than 3 such MFs (an infinite sigma) this frame verified nothing to compare with.
            double disagree = 0.0;
            if (tr && std::isfinite(re->stereo_pose_sigma_px))
              for (int i = 0; i < init.mfCount(); ++i)
                if (!re->predicted_left[size_t(i)] && !re->predicted_right[size_t(i)])
                  disagree = std::max({disagree, (tr->mf_left[size_t(i)] - re->mf_left[size_t(i)]).norm(),
                                       (tr->mf_right[size_t(i)] - re->mf_right[size_t(i)]).norm()});
            if (tr && disagree > ro.previous_frame_agreement_px) {
              f.events.push_back({"reinit_previous_frame_rejected", View::Left, -1,
                                  why.str() + ": tracked to this frame, it misses this frame's MFs seen in both "
                                  "views by " + std::to_string(disagree) + " px: kept this frame"});
            } else if (tr) {
              f.events.push_back({"reinit_previous_frame", View::Left, -1,
                                  why.str() + ": re-initialized there and tracked to this frame"});
              f.events.insert(f.events.end(), rp->events.begin(), rp->events.end());
              controller.emplace(std::move(*c));
              via_previous = std::move(*tr);
            } else {
              f.events.push_back({"reinit_previous_frame_failed", View::Left, -1, why.str() + ": " + tr.message()});
            }
          } else {
            f.events.push_back({"reinit_previous_frame_rejected", View::Left, -1, why.str() + ": kept this frame"});
          }
        }
        if (via_previous) {
          // Tracked from the previous frame to this one: the first motion spans that interval.
          motion_interval = entry.t - previous->t;
          tracked_t = entry.t;
          result.detected_frame = entry.index;
          f.state = kStateReinit;
          takeTracked(f, *via_previous);
        } else if (!re) {
          f.events.push_back({"reinit_failed", View::Left, -1, re.message()});
        } else {
          f.events.insert(f.events.end(), re->events.begin(), re->events.end());
          auto c = start(*left, *right, *re);
          if (!c) {
            f.events.push_back({"reinit_failed", View::Left, -1, c.message()});
          } else {
            controller.emplace(std::move(*c));
            tracked_t = entry.t;
            result.detected_frame = entry.index;
            f.state = kStateReinit;
            f.mf_left = controller->last().mf_left;
            f.mf_right = controller->last().mf_right;
            f.mf_3d = controller->last().mf_3d;
            f.events.insert(f.events.end(), controller->last().events.begin(), controller->last().events.end());
          }
        }
      }
      // The frame the detector just saw without firing: the look-back frame of re-initialization.
      if (!controller && det && !det->detected()) previous = HeldFrame{entry.index, *left, *right, entry.t};
    } else {
      const double steps = motion_interval > 0.0 && entry.t > tracked_t ? (entry.t - tracked_t) / motion_interval : 1.0;
      auto tr = controller->track(*left, *right, steps, entry.t > tracked_t ? entry.t - tracked_t : std::numeric_limits<double>::quiet_NaN());
      if (tr) {
        motion_interval = entry.t - tracked_t;
        tracked_t = entry.t;
      }
      if (!tr) {
        f.state = kStateSkipped;
        f.note = tr.message();
        f.events.push_back({"frame_skipped", View::Left, -1, f.note});
      } else {
        takeTracked(f, *tr);
        if (!tr->fine_path.empty()) f.note = "fine: " + tr->fine_path;
      }
    }
    FramePair pair;
    if (left && right) pair = {*left, *right};
    if (sink)
      if (auto s = sink(f, pair); !s) return makeError("track: frame " + std::to_string(f.index) + ": " + s.message());
    result.frames.push_back(std::move(f));
  }
  return result;
}

}  // namespace pm
