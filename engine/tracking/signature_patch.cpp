#include "engine/tracking/signature_patch.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "engine/tracking/mf_refinement.h"

namespace pm {

cv::Rect signaturePatchRect(const Vec2& mf, int patch_px, cv::Size image) {
  if (!std::isfinite(mf.x()) || !std::isfinite(mf.y())) return {};
  const int half = patch_px / 2;
  const int cx = static_cast<int>(std::lround(mf.x())), cy = static_cast<int>(std::lround(mf.y()));
  return cv::Rect(cx - half, cy - half, patch_px, patch_px) & cv::Rect(0, 0, image.width, image.height);
}

double backgroundThreshold(const cv::Mat& absdiff, const SignaturePatchOptions& o, cv::Rect region) {
  double max_v = 0.0;
  const cv::Rect r = region.area() > 0 ? region & cv::Rect(0, 0, absdiff.cols, absdiff.rows)
                                       : cv::Rect(0, 0, absdiff.cols, absdiff.rows);
  if (r.area() > 0) cv::minMaxLoc(absdiff(r), nullptr, &max_v);
  return std::max(o.bdiff_ratio * max_v, o.min_threshold_grey);
}

cv::Mat binaryPatch(const cv::Mat& absdiff, const cv::Rect& rect, double threshold) {
  cv::Mat out(rect.size(), CV_8U);
  // Pixels "greater or equal than the threshold" are 1 (4.2.4).
  const int t = static_cast<int>(std::ceil(threshold));
  for (int y = 0; y < rect.height; ++y) {
    const uchar* s = absdiff.ptr<uchar>(rect.y + y) + rect.x;
    uchar* d = out.ptr<uchar>(y);
    for (int x = 0; x < rect.width; ++x) d[x] = s[x] >= t ? 1 : 0;
  }
  return out;
}

double patchSimilarity(const cv::Mat& a, const cv::Mat& b) {
  const int w = std::min(a.cols, b.cols), h = std::min(a.rows, b.rows);
  if (w <= 0 || h <= 0) return 0.0;
  int differ = 0;
  for (int y = 0; y < h; ++y) {
    const uchar* pa = a.ptr<uchar>(y);
    const uchar* pb = b.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) differ += pa[x] != pb[x];
  }
  return 1.0 - static_cast<double>(differ) / (static_cast<double>(w) * h);
}

SignaturePatches makeSignaturePatches(const cv::Mat& frame, const cv::Mat& background,
                                      const std::vector<Vec2>& mfs, const SignaturePatchOptions& o) {
  cv::Mat diff;
  cv::absdiff(frame, background, diff);
  cv::Rect region;
  if (o.max_over_mf_roi) region = mfRoi(mfs, o.patch_px / 2 + 1, frame.size());
  const double t = backgroundThreshold(diff, o, region);
  SignaturePatches out;
  for (const auto& m : mfs) {
    const cv::Rect r = signaturePatchRect(m, o.patch_px, frame.size());
    out.rects.push_back(r);
    out.patches.push_back(r.area() > 0 ? binaryPatch(diff, r, t) : cv::Mat());
  }
  return out;
}

}  // namespace pm
