#include "engine/tracking/stereo_corner_noise.h"

#include <cmath>
#include <cstdio>

#include "engine/tracking/noise_scaled_options.h"

namespace pm {

std::string StereoCornerNoise::describe() const {
  char s[200];
  std::snprintf(s, sizeof s,
                "noise %.2f grey (CamL %.2f, CamR %.2f) above %.2f: disagreement limit %.2f px, cornerSubPix "
                "disparity weight %.3f",
                measured_sigma_grey, left_grey, right_grey, measured_sigma_grey / ratio, options.max_disagreement_px,
                options.corner_disparity_weight);
  return s;
}

StereoCornerNoise stereoCornerOptionsAtNoise(const StereoCornerOptions& o, const cv::Mat& left, const cv::Mat& right,
                                             const std::vector<Vec2>& pl, const std::vector<Vec2>& pr) {
  StereoCornerNoise out;
  out.options = o;
  if (!o.enabled || !(o.noise_reference_sigma_grey > 0.0)) return out;
  out.left_grey = mfRegionNoiseSigma(left, pl, o.noise_roi_margin_px);
  out.right_grey = mfRegionNoiseSigma(right, pr, o.noise_roi_margin_px);
  out.measured_sigma_grey = std::sqrt(0.5 * (out.left_grey * out.left_grey + out.right_grey * out.right_grey));
  if (!(out.measured_sigma_grey > o.noise_reference_sigma_grey)) return out;
  out.ratio = out.measured_sigma_grey / o.noise_reference_sigma_grey;
  out.options.max_disagreement_px = o.max_disagreement_px * out.ratio;
  out.options.corner_disparity_weight = o.corner_disparity_weight / (out.ratio * out.ratio);
  return out;
}

}  // namespace pm
