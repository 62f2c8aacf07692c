#pragma once
// Per-MF local search after the global init -> current alignment of re-initialization (issue 5,
// our addition to thesis 4.2.2): one homography is a few px off on a curved skin, so each MF's
// 21x21 init patch, warped by the homography (scale, foreshortening, keystone removed), is
// located by zero-mean normalized cross-correlation (ZNCC) in a small window of the current
// frame around its predicted position. An optional per-MF constraint (the epipolar band of the
// CamR search) restricts the candidate positions.

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm {

struct LocalSearchParams {
  int patch_px = 21;         // template side (odd)
  int radius_px = 10;        // searched offsets: [-radius, radius]^2 around the prediction
  double min_score = 0.5;    // ZNCC peak below this -> no match
  double ambiguity = 0.05;
  double min_contrast = 2.0; // template grey-level std. dev. below this: no match   // peaks this close to the best: the nearest to the prediction wins
};

struct LocalMatches {
  std::vector<Vec2> points;    // current-frame positions (the prediction where !valid)
  std::vector<bool> valid;     // peak >= min_score, inside the window and the image
  std::vector<double> score;   // ZNCC peak (-1 when not searched)
};

// `allowed(i, p)`: may MF i be at current-frame pixel p (empty function: everywhere).
LocalMatches localSearch(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& init_mfs,
                         const Mat3& init_to_cur, const LocalSearchParams& params,
                         const std::function<bool(int, const Vec2&)>& allowed = {});

}  // namespace pm
