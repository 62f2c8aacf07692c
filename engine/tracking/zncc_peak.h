#pragma once
// The best placement of a small 8-bit template in a window by ZNCC, with the scores of
// cv::matchTemplate(TM_CCOEFF_NORMED) but without its per-call DFT (object detection's arrival
// rule; reusable by any small-window ZNCC search).

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace pm {

// An 8-bit template with the statistics TM_CCOEFF_NORMED needs, computed once.
struct ZnccTemplate {
  ZnccTemplate() = default;
  explicit ZnccTemplate(const cv::Mat& t);  // CV_8UC1 (a view, not copied); empty: unusable
  cv::Mat pixels;
  double mean = 0.0;
  double norm = 0.0;  // sqrt(sum of (t - mean)^2)
  bool flat = false;  // zero variance: every placement scores 1, as in cv::matchTemplate
  // The correlation's weights: rows 2p and 2p+1 of column x packed as two int16 (low: row 2p;
  // high: row 2p+1, 0 past the last row), (rows + 1) / 2 rows of `cols` (zncc_peak.cpp).
  std::vector<int32_t> pair_weights;
};

struct ZnccPeak {
  cv::Point at;       // top-left of the best placement inside the window
  float score = 0.f;  // its ZNCC
};

// Which code computes the cross-correlation. Every kernel gives the same result bit for bit (the
// correlation is exact integer arithmetic); Auto takes the fastest the CPU has (AVX2 on x86-64,
// else OpenCV's 128-bit intrinsics). The others are for tests and benchmarks.
enum class ZnccKernel { Auto, Simd128, Scalar };

// The best placement of a template inside a CV_8UC1 window (at least the template's size) by
// ZNCC: the scores of cv::matchTemplate(TM_CCOEFF_NORMED) (same normalization and guards, but an
// exact integer cross-correlation instead of its DFT) and cv::minMaxLoc's choice (the first
// maximum, row-major). On the arrival rule's +-48 px half-resolution window (10x10 in 58x58)
// this takes ~12 us against matchTemplate's ~75 us (bench_detection BM_MfSearch_*), which
// allocates, transforms and builds integral images on every call. Templates up to 33025 pixels
// (exact int32 correlation; larger ones throw).
// matchTemplate's float DFT errs by up to ~5e-4, so where two placements score within that of
// each other the two may pick different ones (4 searches in the 16 simulator runs of seeds 1
// and 2; no detected frame changed, one median offset of an undetected frame moved by 1 px).
ZnccPeak bestZncc(const cv::Mat& window, const ZnccTemplate& templ, ZnccKernel kernel = ZnccKernel::Auto);

}  // namespace pm
