#include "engine/tracking/track_pipeline.h"

#include <optional>

#include "engine/tracking/object_detector.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/tracking_controller.h"

namespace pm {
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
  ArrivalDetector detector(std::move(*created));

  TrackResult result;
  result.dataset = ds.dir;
  result.panel_type = init.panel_type;
  result.supervision = options.tracking.supervision;
  result.mf_count = init.mfCount();
  std::optional<TrackingController> controller;

  for (const FrameEntry& entry : ds.frames) {
    TrackFrameResult f;
    f.index = entry.index;
    f.t = entry.t;
    f.state = controller ? kStateTracking : kStateWaiting;
    auto left = ds.loadFrame(entry.index, View::Left);
    auto right = ds.loadFrame(entry.index, View::Right);
    if (!left || !right) {
      f.state = kStateSkipped;
      f.note = !left ? left.message() : right.message();
      f.events.push_back({"frame_skipped", !left ? View::Left : View::Right, -1, f.note});
    } else if (!controller && options.start_frame && entry.index < *options.start_frame) {
      // waiting for the forced start frame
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
        auto re = reinitialize(init, ds.sspme, *left, *right, options.reinitialization);
        if (!re) {
          f.events.push_back({"reinit_failed", View::Left, -1, re.message()});
        } else {
          f.events.insert(f.events.end(), re->events.begin(), re->events.end());
          auto c = TrackingController::create(ds.sspme,
                                              {*left, *right, re->mf_left, re->mf_right, init.init_left,
                                               init.init_right, init.mf_left, init.mf_right, init.mf_3d},
                                              options.tracking);
          if (!c) {
            f.events.push_back({"reinit_failed", View::Left, -1, c.message()});
          } else {
            controller.emplace(std::move(*c));
            result.detected_frame = entry.index;
            f.state = kStateReinit;
            f.mf_left = controller->last().mf_left;
            f.mf_right = controller->last().mf_right;
            f.mf_3d = controller->last().mf_3d;
            f.events.insert(f.events.end(), controller->last().events.begin(), controller->last().events.end());
          }
        }
      }
    } else {
      auto tr = controller->track(*left, *right);
      if (!tr) {
        f.state = kStateSkipped;
        f.note = tr.message();
        f.events.push_back({"frame_skipped", View::Left, -1, f.note});
      } else {
        f.mf_left = tr->mf_left;
        f.mf_right = tr->mf_right;
        f.mf_3d = tr->mf_3d;
        f.motion = tr->motion;
        f.motion_valid = tr->motion_valid;
        f.pose = tr->pose;
        f.events = std::move(tr->events);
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
