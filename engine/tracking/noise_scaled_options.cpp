#include "engine/tracking/noise_scaled_options.h"

#include <algorithm>
#include <cmath>

#include "engine/tracking/noise_estimate.h"

namespace pm {

double mfRegionNoiseSigma(const cv::Mat& grey, const std::vector<Vec2>& mfs, int margin_px) {
  if (grey.empty() || grey.type() != CV_8UC1) return 0.0;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  int finite = 0;
  for (const Vec2& p : mfs)
    if (p.allFinite()) {
      ++finite;
      x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
    }
  cv::Rect roi(0, 0, grey.cols, grey.rows);
  if (finite >= 2) {
    const int l = std::max(0, int(std::floor(x0)) - margin_px), t = std::max(0, int(std::floor(y0)) - margin_px);
    const int r = std::min(grey.cols, int(std::ceil(x1)) + margin_px + 1);
    const int b = std::min(grey.rows, int(std::ceil(y1)) + margin_px + 1);
    if (r - l >= 3 && b - t >= 3) roi = cv::Rect(l, t, r - l, b - t);
  }
  return estimateNoiseSigma(grey(roi));
}

NoiseScaling noiseScaling(double measured_sigma_grey, const TrackingOptions& options) {
  NoiseScaling s;
  s.measured_sigma_grey = measured_sigma_grey;
  s.assumed_sigma_grey = options.noise.thresholds_sigma_grey;
  if (std::isfinite(measured_sigma_grey) && s.assumed_sigma_grey > 0.0 && measured_sigma_grey > s.assumed_sigma_grey) {
    s.ratio = measured_sigma_grey / s.assumed_sigma_grey;
    s.excess_variance_grey2 = measured_sigma_grey * measured_sigma_grey - s.assumed_sigma_grey * s.assumed_sigma_grey;
  }
  return s;
}

TrackingOptions scaleTrackingOptionsToNoise(const TrackingOptions& options, const NoiseScaling& s) {
  TrackingOptions o = options;
  if (s.ratio > 1.0) {
    o.fine.image_drift_px *= s.ratio;
    o.motion_prior.image_sigma_px *= s.ratio;
  }
  return o;
}

}  // namespace pm
