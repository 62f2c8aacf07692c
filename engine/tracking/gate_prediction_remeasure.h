#pragma once
// Set-up (our addition beyond thesis 5.4.3.1; why and the threshold: GatePredictionRemeasureOptions
// in setup_options.h): a CamR corner refined around the coarse gate's prediction is re-measured
// where the stereo corner step's registration found CamL's MF, when that registration landed
// outside the window the predicted corner was refined in. The re-measured point must be a
// Shi-Tomasi corner there (the set-up's CamR refinement, 4.2.1, with the corner model paired with
// CamL's as at set-up), lie on CamL's epipolar line, and the stereo corner step's registration
// started from it must land within the window again (min_disagreement_px); the pair then goes
// through the stereo corner step like any measured pair. Otherwise the points stay as they are.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/corner_model_fit.h"
#include "engine/tracking/events.h"
#include "engine/tracking/setup_options.h"
#include "engine/tracking/stereo_corner_refinement.h"

namespace pm {

// CamL's corner-model outcome per MF after the set-up's pairing (keepCornerModelInBothViews):
// status and the cornerSubPix point before the model.
struct LeftCornerModels {
  std::vector<CornerModelStatus> status;
  std::vector<Vec2> corner_points;
};

// `left`/`right`: CV_8UC1; `pl`/`pr`: image pixels after refineStereoCorners, `first` its result;
// `predicted`: StereoCorrespondence::predicted. Returns per MF whether it was re-measured; events
// `gate_prediction_remeasured` / `gate_prediction_kept` (View::Right) say what happened and why.
std::vector<bool> remeasureGatePredictions(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig,
                                           std::vector<Vec2>& pl, std::vector<Vec2>& pr,
                                           const std::vector<bool>& predicted, const StereoCornerResult& first,
                                           const LeftCornerModels& left_models, const SetupOptions& options,
                                           std::vector<SupervisionEvent>* events = nullptr);

}  // namespace pm
