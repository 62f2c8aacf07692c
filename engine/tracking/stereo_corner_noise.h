#pragma once
// The stereo corner refinement's options at the measured sensor noise (our addition; why and the
// parameters: StereoCornerOptions::noise_reference_sigma_grey in setup_options.h). Used by the
// set-up on its init frames and by re-initialization on the current frames.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct StereoCornerNoise {
  StereoCornerOptions options;       // as given when ratio == 1 (unchanged, bit for bit)
  double measured_sigma_grey = 0.0;  // RMS of the views' noise around the MFs
  double left_grey = 0.0, right_grey = 0.0;
  double ratio = 1.0;                // max(1, measured / noise_reference_sigma_grey)
  // "noise N grey (CamL a, CamR b) above R: disagreement limit L px, cornerSubPix disparity weight W"
  std::string describe() const;
};

// `left` / `right`: CV_8UC1 frames; `pl` / `pr`: the MFs about to be refined (image pixels; NaN
// entries are ignored). A non-positive noise_reference_sigma_grey leaves `o` unchanged.
StereoCornerNoise stereoCornerOptionsAtNoise(const StereoCornerOptions& o, const cv::Mat& left, const cv::Mat& right,
                                             const std::vector<Vec2>& pl, const std::vector<Vec2>& pr);

}  // namespace pm
