#pragma once
// Pyramidal Lucas-Kanade between successive frames of one view (thesis 4.4.1): Bouguet's
// pyramid is built once per frame (with its Scharr derivatives) and reused as the "previous"
// pyramid of the next frame, so each frame costs one pyramid per view plus the MF windows.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/lk_brightness_change.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct FramePyramid {
  std::vector<cv::Mat> levels;  // cv::buildOpticalFlowPyramid layout (image, derivatives, ...)
  cv::Size size;
  bool empty() const { return levels.empty(); }
};

// `grey` must be CV_8UC1.
FramePyramid buildFramePyramid(const cv::Mat& grey, const TrackingLkOptions& options);

struct LkTrack {
  std::vector<Vec2> position;   // LK result (image pixels); the start position where !ok
  std::vector<bool> ok;         // converged, inside the image and residual <= gate
  std::vector<double> residual; // sum of |difference| over the window (see TrackingLkOptions)
  // TrackingLkOptions::brightness_change: the photometric refit of each MF that LK tracked
  // (lk_brightness_change.h); not applied here: applyBrightnessChanges() needs both views.
  std::vector<BrightnessChange> brightness;
};

// Tracks `from` (positions in `previous`) into `current`. `guess` (same size, or empty) is the
// starting position in `current` (e.g. predicted by the previous motion); empty = `from`.
LkTrack trackLk(const FramePyramid& previous, const FramePyramid& current,
                const std::vector<Vec2>& from, const std::vector<Vec2>& guess,
                const TrackingLkOptions& options);

// Where both views' brightness fits of an MF agree (brightnessChangesAgree), their positions and
// residuals replace LK's in both tracks (ok re-evaluated against the residual gate). Returns the
// MFs changed.
std::vector<size_t> applyBrightnessChanges(LkTrack& left, LkTrack& right, const TrackingLkOptions& options);

}  // namespace pm
