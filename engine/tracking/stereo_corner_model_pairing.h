#pragma once
// Stereo pairing of the corner model's corners (our addition; CornerModelOptions::
// pair_max_move_px). The model is fitted in each view alone (corner_model_fit.h), so its error is
// independent per view: under blur each fit's corner is off by a few tenths of a pixel, more
// where the model kind does not match the recess (door blur 2-3: a wedge on a junction ~1 px;
// the views can even choose different kinds for the same MF), and the difference of two
// independent errors is a disparity error: 0.3 px is ~6 mm of depth at 3.1 m. Like is paired with
// like instead:
// - an MF whose model was accepted in both views takes its disparity from registering CamL's
//   model neighbourhood into CamR by LK (StereoCornerOptions' 9x9 window, no pyramid, started at
//   CamR's model corner), which sees the same blur in both views; its position is the mean of
//   the two views' model corners carried by that disparity;
// - an MF whose model was accepted in one view only (A) while the other's (B) failed or found
//   its corner sharp keeps B's point no longer: that is a cornerSubPix corner with its own blur
//   bias, or one that slid along a blurred wedge (door blur 3, seed 1, MF 1: CamR 9 px off while
//   CamL's model corner was 1.3 px off; 155 mm of depth). B takes A's model corner registered
//   into B (same window, two pyramid levels), started at the set-up's match of A's matched point
//   moved as A moved since; B's status becomes Transferred.
// Each registration is kept only when it converges within pair_max_move_px of its start.
// Where B has no fit at all (Disabled, OutsideImage) nothing changes.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/corner_model_fit.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct CornerModelPairing {
  std::vector<bool> registered;   // both views' model corners, disparity from the registration
  std::vector<bool> transferred;  // one view's model corner registered into the other
};

// `left` / `right` CV_8UC1; per MF in the same order: the points (moved in place), the corner
// model's status (a transferred view's becomes Transferred) and the matched pair the CamL ->
// CamR matching made (`left_matched` the CamL points it started from, `right_matched` where it
// ended; NaN: unknown, that MF is not transferred).
CornerModelPairing pairCornerModels(const cv::Mat& left, std::vector<Vec2>& left_points,
                                    std::vector<CornerModelStatus>& left_status,
                                    const std::vector<Vec2>& left_matched, const cv::Mat& right,
                                    std::vector<Vec2>& right_points, std::vector<CornerModelStatus>& right_status,
                                    const std::vector<Vec2>& right_matched, const CornerModelOptions& options,
                                    int lk_window_px);

}  // namespace pm
