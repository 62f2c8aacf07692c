#pragma once
// Tracking thresholds adapted to the measured image noise (ImageNoiseOptions, tracking_options.h).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

// The noise the tracking thresholds hold for (noise.thresholds_sigma_grey) against the measured one.
struct NoiseScaling {
  double measured_sigma_grey = 0.0;  // estimateNoiseSigma of the start frames (RMS of the views)
  double assumed_sigma_grey = 0.0;   // ImageNoiseOptions::thresholds_sigma_grey
  // max(1, measured / assumed): the factor of the image-space tolerances
  double ratio = 1.0;
  // max(0, measured^2 - assumed^2): the noise variance beyond the assumed one (grey^2), removed
  // from both windows' variances by the reference match's ZNCC (registerToReference)
  double excess_variance_grey2 = 0.0;
};

// Noise of one view's frame over the bounding box of its finite MFs plus `margin_px`, clipped
// to the image (the whole image with fewer than 2 finite MFs). 0 for a non-CV_8UC1 image.
double mfRegionNoiseSigma(const cv::Mat& grey, const std::vector<Vec2>& mfs, int margin_px);

// The scaling for a measured noise (grey levels) against options.noise.thresholds_sigma_grey.
NoiseScaling noiseScaling(double measured_sigma_grey, const TrackingOptions& options);

// `options` with fine.image_drift_px and motion_prior.image_sigma_px multiplied by s.ratio
// (a ratio of 1 returns them unchanged, bit for bit).
TrackingOptions scaleTrackingOptionsToNoise(const TrackingOptions& options, const NoiseScaling& s);

}  // namespace pm
