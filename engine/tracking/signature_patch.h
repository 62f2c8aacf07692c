#pragma once
// Binary signature patches by background subtraction (thesis 4.2.4): |I - B| is binarized at
// T_bdiff of its maximum (1 = something now covers the background), and a 21x21 patch centred on
// each MF (clipped to the image) is its signature. Similarity of two patches is
// 1 - d_H / A_patch (Hamming distance over the patch area): 1 for identical patches.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/setup_options.h"

namespace pm {

// Patch rectangle centred on the rounded MF position, clipped to the image (may be empty).
cv::Rect signaturePatchRect(const Vec2& mf, int patch_px, cv::Size image);

// Binarization threshold (grey levels) for |frame - background|: T_bdiff * max over `region`
// (the whole image when empty), at least options.min_threshold_grey. absdiff is CV_8U.
double backgroundThreshold(const cv::Mat& absdiff, const SignaturePatchOptions& options,
                           cv::Rect region = {});

// 0/1 CV_8U patch of `absdiff` >= threshold inside `rect`.
cv::Mat binaryPatch(const cv::Mat& absdiff, const cv::Rect& rect, double threshold);

// 1 - (number of differing pixels) / (patch area). Patches of different sizes compare over
// their common top-left aligned part (only happens when one was clipped by the border).
double patchSimilarity(const cv::Mat& a, const cv::Mat& b);

struct SignaturePatches {
  std::vector<cv::Rect> rects;
  std::vector<cv::Mat> patches;
};
SignaturePatches makeSignaturePatches(const cv::Mat& frame, const cv::Mat& background,
                                      const std::vector<Vec2>& mfs,
                                      const SignaturePatchOptions& options);

}  // namespace pm
