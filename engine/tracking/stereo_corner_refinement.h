#pragma once
// Stereo-consistent refinement of corner MFs (our addition beyond thesis 4.2.1 / 5.4.3.1; why and
// every parameter: StereoCornerOptions in setup_options.h). Each view's corner is first moved to
// the intersection of its long straight edges (corner_edge_refinement.h); the disparity is then
// measured by registering CamL's neighbourhood of the MF into CamR (translation LK, one level),
// and both views take the mean of the two per-view estimates carried across by that disparity:
// the 2D position keeps the edges' accuracy (averaged over the views). The disparity they get
// mixes the registration's with the incoming (cornerSubPix) points' by
// options.corner_disparity_weight (two estimates with different per-MF biases; setup_options.h).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/events.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct StereoCornerResult {
  std::vector<bool> applied;    // per MF: both views moved
  std::vector<double> edge_shift_left, edge_shift_right;  // |edge intersection - start|, px (0 = none)
  // Per MF: where the registration put CamL's MF (its edge corner) in CamR, and the distance of
  // that point from the per-view CamR corner (|d - per-view disparity|); NaN where no
  // registration ran or it failed.
  std::vector<Vec2> registered_right;
  std::vector<double> disagreement_px;
};

// `left`/`right`: CV_8UC1 images; `pl`/`pr`: the same MFs in image pixels (cornerSubPix results),
// changed in place where `use[i]` (both views have a corner) and the registration agrees with the
// per-view disparity within options.max_disagreement_px. Events ("stereo_corner_kept") say why
// an MF was left alone.
StereoCornerResult refineStereoCorners(const cv::Mat& left, const cv::Mat& right, std::vector<Vec2>& pl,
                                       std::vector<Vec2>& pr, const std::vector<bool>& use,
                                       const StereoCornerOptions& options,
                                       std::vector<SupervisionEvent>* events = nullptr);

}  // namespace pm
