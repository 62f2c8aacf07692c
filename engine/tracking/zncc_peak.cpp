#include "engine/tracking/zncc_peak.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

namespace pm {

ZnccTemplate::ZnccTemplate(const cv::Mat& t) : pixels(t) {
  CV_Assert(t.empty() || t.type() == CV_8UC1);
  if (t.empty()) return;
  // As cv::matchTemplate (TM_CCOEFF_NORMED) derives them, so that the scores are the same.
  cv::Scalar m, sdv;
  cv::meanStdDev(t, m, sdv);
  const double var = sdv[0] * sdv[0];
  mean = m[0];
  flat = var < DBL_EPSILON;
  norm = std::sqrt(var) / std::sqrt(1.0 / (double(t.rows) * t.cols));
}

ZnccPeak bestZncc(const cv::Mat& window, const ZnccTemplate& templ) {
  const cv::Mat& t = templ.pixels;
  CV_Assert(window.type() == CV_8UC1 && !t.empty() && window.rows >= t.rows && window.cols >= t.cols);
  const int th = t.rows, tw = t.cols, rows = window.rows - th + 1, cols = window.cols - tw + 1;
  if (templ.flat) return {cv::Point(0, 0), 1.0f};  // cv::matchTemplate fills the result with 1
  // Box sums of the window's grey levels and their squares (integral images, exact in int64).
  const int iw = window.cols + 1;
  std::vector<int64_t> sum(size_t(iw) * (window.rows + 1), 0), sq(sum.size(), 0);
  for (int y = 0; y < window.rows; ++y) {
    const uchar* w = window.ptr<uchar>(y);
    int64_t rs = 0, rq = 0;
    for (int x = 0; x < window.cols; ++x) {
      rs += w[x];
      rq += int64_t(w[x]) * w[x];
      sum[size_t(y + 1) * iw + x + 1] = sum[size_t(y) * iw + x + 1] + rs;
      sq[size_t(y + 1) * iw + x + 1] = sq[size_t(y) * iw + x + 1] + rq;
    }
  }
  auto box = [&](const std::vector<int64_t>& s, int x, int y) {
    return double(s[size_t(y + th) * iw + x + tw] - s[size_t(y) * iw + x + tw] - s[size_t(y + th) * iw + x] +
                  s[size_t(y) * iw + x]);
  };
  const double inv_area = 1.0 / (double(th) * tw);
  std::vector<int32_t> corr(static_cast<size_t>(cols));
  ZnccPeak best{cv::Point(0, 0), -std::numeric_limits<float>::infinity()};
  for (int y = 0; y < rows; ++y) {
    // One row of placements: the raw cross-correlation, exact in int32 (441 * 255^2 < 2^31).
    // Blocks of 16 neighbouring placements keep their sums in registers over all template taps.
    // Two horizontal taps at once: the window's pixels at tx and tx + 1 interleaved, multiplied
    // by (t[tx], t[tx+1]) and pair-summed into int32 (pmaddwd; grey levels fit int16). Every
    // 8-pixel load ends inside the window (x + 15 + tx + 1 < cols + tw - 1 for tx + 1 < tw).
    int x = 0;
#if CV_SIMD128
    for (; x + 16 <= cols; x += 16) {
      cv::v_int32x4 a0 = cv::v_setzero_s32(), a1 = a0, a2 = a0, a3 = a0;
      for (int ty = 0; ty < th; ++ty) {
        const uchar* w = window.ptr<uchar>(y + ty) + x;
        const uchar* tr = t.ptr<uchar>(ty);
        for (int tx = 0; tx < tw; tx += 2) {
          const bool pair = tx + 1 < tw;
          const cv::v_int16x8 weights =
              cv::v_reinterpret_as_s16(cv::v_setall_u32(uint32_t(tr[tx]) | (pair ? uint32_t(tr[tx + 1]) << 16 : 0u)));
          const cv::v_int16x8 p0 = cv::v_reinterpret_as_s16(cv::v_load_expand(w + tx));
          const cv::v_int16x8 p1 = cv::v_reinterpret_as_s16(cv::v_load_expand(w + tx + 8));
          const cv::v_int16x8 q0 = pair ? cv::v_reinterpret_as_s16(cv::v_load_expand(w + tx + 1)) : cv::v_setzero_s16();
          const cv::v_int16x8 q1 = pair ? cv::v_reinterpret_as_s16(cv::v_load_expand(w + tx + 9)) : cv::v_setzero_s16();
          cv::v_int16x8 z0, z1, z2, z3;
          cv::v_zip(p0, q0, z0, z1);
          cv::v_zip(p1, q1, z2, z3);
          a0 += cv::v_dotprod(z0, weights);
          a1 += cv::v_dotprod(z1, weights);
          a2 += cv::v_dotprod(z2, weights);
          a3 += cv::v_dotprod(z3, weights);
        }
      }
      cv::v_store(&corr[size_t(x)], a0);
      cv::v_store(&corr[size_t(x + 4)], a1);
      cv::v_store(&corr[size_t(x + 8)], a2);
      cv::v_store(&corr[size_t(x + 12)], a3);
    }
#endif
    for (; x < cols; ++x) {
      int32_t acc = 0;
      for (int ty = 0; ty < th; ++ty) {
        const uchar* w = window.ptr<uchar>(y + ty) + x;
        const uchar* tr = t.ptr<uchar>(ty);
        for (int tx = 0; tx < tw; ++tx) acc += int32_t(tr[tx]) * w[tx];
      }
      corr[size_t(x)] = acc;
    }
    // Normalization and its guards exactly as cv::matchTemplate's common_matchTemplate.
    for (int x = 0; x < cols; ++x) {
      const double s = box(sum, x, y), wnd_sum2 = box(sq, x, y);
      const double wnd_mean2 = s * s * inv_area;
      double num = double(corr[size_t(x)]) - s * templ.mean;
      const double diff2 = std::max(wnd_sum2 - wnd_mean2, 0.0);
      const double d = diff2 <= std::min(0.5, 10 * FLT_EPSILON * wnd_sum2) ? 0.0 : std::sqrt(diff2) * templ.norm;
      if (std::abs(num) < d)
        num /= d;
      else if (std::abs(num) < d * 1.125)
        num = num > 0 ? 1 : -1;
      else
        num = 0;
      const float score = float(num);
      if (score > best.score) best = {cv::Point(x, y), score};  // the first maximum, as cv::minMaxLoc
    }
  }
  return best;
}

}  // namespace pm
