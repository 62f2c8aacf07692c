#pragma once
// Image noise for the set-up fits' acceptance tests (corner model, hole centre, silhouette corner).

#include <opencv2/core.hpp>

namespace pm {

// Robust noise estimate of a CV_8UC1 image region (Immerkaer 1996, "Fast noise variance
// estimation", with the median of |I * M| in place of its mean so that edges do not inflate it):
// sigma_n = 1.4826 median|I * M| / 6, M the 3x3 mask [1 -2 1; -2 4 -2; 1 -2 1] (|M|^2 = 36).
// Grey levels; 0 for an image smaller than 3x3 or of another type.
double estimateNoiseSigma(const cv::Mat& grey);

}  // namespace pm
