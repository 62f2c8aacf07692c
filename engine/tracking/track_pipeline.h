#pragma once
// Tracking over a recorded dataset (SPEC pipeline steps 3-5): per frame pair, object detection
// until the part is detected, then re-initialization of the MFs on that frame, then the tracking
// controller on every following frame. A missing, unreadable or wrong-size frame is logged in
// its frame result (state "skipped") and skipped; tracking continues from the last good frame.
// Never reads DS/truth.

#include <functional>
#include <optional>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/dataset/dataset.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"
#include "engine/tracking/track_result.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct TrackPipelineOptions {
  DetectionOptions detection;                // until the part is detected (4.2.4)
  ReinitializationOptions reinitialization;  // on the detection frame (4.2.2, 5.4.3.2)
  TrackingOptions tracking;                  // every following frame (4.4, 5.2-5.4)
  // Diagnostic: skip object detection and re-initialize at this frame (the first good frame at
  // or after it). For measuring the tracker when detection does not fire; empty = detect.
  std::optional<int> start_frame;
};

// The decoded pair a frame was tracked on, handed to the sink so a viewer need not decode the
// files again. Both empty when the frame was skipped.
struct FramePair {
  cv::Mat left, right;  // CV_8UC1, shared with the pipeline: read-only
};

// Called once per frame, in order, as soon as the frame is done (e.g. to record it).
using FrameSink = std::function<Status(const TrackFrameResult&, const FramePair&)>;

// Fails when the initialization data does not fit the dataset (image size, no MFs) or when the
// sink fails; frame-level problems are logged in the result instead.
Expected<TrackResult> runTrackPipeline(const Dataset& dataset, const InitializationData& init,
                                       const TrackPipelineOptions& options,
                                       const FrameSink& sink = {});

}  // namespace pm
