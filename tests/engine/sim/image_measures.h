#pragma once
// Image measures used by the simulator's acceptance tests and documented in docs/simulator.md.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm::simtest {

// Shi-Tomasi as the set-up uses it (cv::goodFeaturesToTrack, quality 0.02, min distance 9,
// then cv::cornerSubPix on a 5x5 window): sub-pixel corner positions.
std::vector<Vec2> shiTomasiCorners(const cv::Mat& grey);
// Distance from `p` to the nearest of `corners` (infinity if none).
double nearestDistance(const std::vector<Vec2>& corners, const Vec2& p);
// Edge contrast at an MF: the pixels of a 15x15 window around it are split in two by Otsu's
// threshold; the contrast is the difference of the two classes' means (noise averages out).
double cornerContrast(const cv::Mat& grey, const Vec2& p);
// Standard deviation of grey in a (2r+1)^2 window (skin uniformity).
double windowStdDev(const cv::Mat& grey, const Vec2& p, int r);

}  // namespace pm::simtest
