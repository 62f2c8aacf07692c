#pragma once
// Pyramidal LK (Bouguet; OpenCV) of a set of MF positions from one image to another, with the
// residual gate of thesis 4.2.1 (see LkOptions::residual_max for the residual's definition).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct LkMatches {
  std::vector<Vec2> points;      // tracked positions (undefined where !valid)
  std::vector<bool> valid;       // found by LK, inside the image and residual <= residual_max
  std::vector<double> residual;  // sum of |differences| over the window (grey levels)
};

// `guess` (same size as `from_points`, or empty) is LK's initial estimate in `to`.
LkMatches trackLk(const cv::Mat& from, const cv::Mat& to, const std::vector<Vec2>& from_points,
                  const LkOptions& options, const std::vector<Vec2>& guess = {});

}  // namespace pm
