// bestZncc (engine/tracking/zncc_peak.h, used by the arrival rule) against cv::matchTemplate(TM_CCOEFF_NORMED) +
// cv::minMaxLoc, which it replaces, and against a double-precision ZNCC computed from its
// definition. matchTemplate correlates by a float DFT, so its scores carry errors of up to a few
// 1e-4 (measured on the simulator datasets); bestZncc's cross-correlation is exact, so it is held
// to the double reference at 1e-5 and to matchTemplate at 1e-3, and its placement must be
// matchTemplate's whenever the best score leads the runner-up by more than that error.
// The kernels (AVX2, 128-bit, scalar) and the pruning of placements that cannot beat the best
// must give the placement and score of the plain implementation they replaced bit for bit: the
// arrival rule's detection frames depend on every per-MF peak.

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/tracking/zncc_peak.h"

namespace {

// ZNCC of `t` at (x, y) of `w` from its definition, in double; 0 for a flat window, as OpenCV.
double referenceZncc(const cv::Mat& w, const cv::Mat& t, int x, int y) {
  const double n = double(t.rows) * t.cols;
  double sw = 0, st = 0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      sw += w.at<uchar>(y + r, x + c);
      st += t.at<uchar>(r, c);
    }
  const double mw = sw / n, mt = st / n;
  double num = 0, vw = 0, vt = 0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const double a = w.at<uchar>(y + r, x + c) - mw, b = t.at<uchar>(r, c) - mt;
      num += a * b;
      vw += a * a;
      vt += b * b;
    }
  return vw <= 0.5 ? 0.0 : num / std::sqrt(vw * vt);
}

// Smooth random texture (noise blurred like the simulator's optics), 8-bit.
cv::Mat texture(int rows, int cols, std::mt19937& rng, double sigma) {
  cv::Mat f(rows, cols, CV_32F);
  std::normal_distribution<float> n(0.f, 40.f);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) f.at<float>(y, x) = n(rng);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigma);
  cv::Mat out;
  f.convertTo(out, CV_8U, 2.0, 128.0);
  return out;
}

struct Case {
  int window_rows, window_cols, templ_size;
};

// The implementation the kernels replaced, kept as the reference: int64 integral images, the
// correlation summed tap by tap, cv::matchTemplate's normalization and guards on every placement.
pm::ZnccPeak plainBestZncc(const cv::Mat& window, const cv::Mat& t) {
  const pm::ZnccTemplate templ(t);
  const int th = t.rows, tw = t.cols, rows = window.rows - th + 1, cols = window.cols - tw + 1;
  if (templ.flat) return {cv::Point(0, 0), 1.0f};
  const int iw = window.cols + 1;
  std::vector<int64_t> sum(size_t(iw) * (window.rows + 1), 0), sq(sum.size(), 0);
  for (int y = 0; y < window.rows; ++y) {
    int64_t rs = 0, rq = 0;
    for (int x = 0; x < window.cols; ++x) {
      const int v = window.at<uchar>(y, x);
      rs += v, rq += int64_t(v) * v;
      sum[size_t(y + 1) * iw + x + 1] = sum[size_t(y) * iw + x + 1] + rs;
      sq[size_t(y + 1) * iw + x + 1] = sq[size_t(y) * iw + x + 1] + rq;
    }
  }
  auto box = [&](const std::vector<int64_t>& s, int x, int y) {
    return double(s[size_t(y + th) * iw + x + tw] - s[size_t(y) * iw + x + tw] - s[size_t(y + th) * iw + x] +
                  s[size_t(y) * iw + x]);
  };
  const double inv_area = 1.0 / (double(th) * tw);
  pm::ZnccPeak best{cv::Point(0, 0), -std::numeric_limits<float>::infinity()};
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      int32_t corr = 0;
      for (int r = 0; r < th; ++r)
        for (int c = 0; c < tw; ++c) corr += int32_t(t.at<uchar>(r, c)) * window.at<uchar>(y + r, x + c);
      const double s = box(sum, x, y), wnd_sum2 = box(sq, x, y);
      const double wnd_mean2 = s * s * inv_area;
      double num = double(corr) - s * templ.mean;
      const double diff2 = std::max(wnd_sum2 - wnd_mean2, 0.0);
      const double d = diff2 <= std::min(0.5, 10 * FLT_EPSILON * wnd_sum2) ? 0.0 : std::sqrt(diff2) * templ.norm;
      if (std::abs(num) < d)
        num /= d;
      else if (std::abs(num) < d * 1.125)
        num = num > 0 ? 1 : -1;
      else
        num = 0;
      if (float(num) > best.score) best = {cv::Point(x, y), float(num)};
    }
  return best;
}

// A window tiled with one random tile (exact repeats: ties at score 1, the first one must win),
// with flat bands (zero-variance placements: the guards) and saturated pixels.
cv::Mat tiledWindow(int rows, int cols, int tile, std::mt19937& rng) {
  cv::Mat t(tile, tile, CV_8U);
  std::uniform_int_distribution<int> level(0, 7);
  for (int y = 0; y < tile; ++y)
    for (int x = 0; x < tile; ++x) t.at<uchar>(y, x) = uchar(level(rng) * 36);  // 0..252, few levels
  cv::Mat w(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) w.at<uchar>(y, x) = t.at<uchar>(y % tile, x % tile);
  w.rowRange(rows / 2, std::min(rows, rows / 2 + 3)).setTo(255);
  w.colRange(0, std::min(cols, 4)).setTo(17);
  return w;
}

TEST(ZnccPeak, EveryKernelGivesThePlainImplementationsPeakBitForBit) {
  std::mt19937 rng(19);
  // The arrival rule's searches at +-48 px (10x10 in 58x58) and +-32 px (42x42), its full-
  // resolution refinement (21x21 in 25x25), odd shapes (tails of the 8-placement blocks, an odd
  // number of template rows, a window of the template's size: one placement), and a wide window
  // whose row sums need int64 (230 * 150 * 255^2 >= 2^31).
  struct Shape {
    int window_rows, window_cols, templ_rows, templ_cols;
  };
  const Shape shapes[] = {{58, 58, 10, 10}, {42, 42, 10, 10}, {25, 25, 21, 21}, {30, 13, 9, 7},
                          {19, 61, 5, 11}, {21, 21, 21, 21}, {160, 230, 150, 150}};
  const pm::ZnccKernel kernels[] = {pm::ZnccKernel::Auto, pm::ZnccKernel::Simd128, pm::ZnccKernel::Scalar};
  int cases = 0, ties = 0;
  for (const Shape& k : shapes) {
    const int trials = k.templ_rows > 100 ? 2 : 12;
    for (int trial = 0; trial < trials; ++trial) {
      const bool tiled = trial % 3 == 2;
      const cv::Mat w = tiled ? tiledWindow(k.window_rows, k.window_cols, 6 + trial % 5, rng)
                              : texture(k.window_rows, k.window_cols, rng, 0.8 + 0.2 * trial);
      // The template: cut from the window (an exact match exists), or independent texture.
      cv::Mat t;
      if (trial % 2 == 0) {
        std::uniform_int_distribution<int> px(0, k.window_cols - k.templ_cols), py(0, k.window_rows - k.templ_rows);
        t = w(cv::Rect(px(rng), py(rng), k.templ_cols, k.templ_rows)).clone();
      } else {
        t = texture(k.templ_rows, k.templ_cols, rng, 1.0 + 0.1 * trial);
      }
      const pm::ZnccPeak want = plainBestZncc(w, t);
      if (tiled && want.score == 1.0f) ++ties;
      const pm::ZnccTemplate templ(t);
      for (pm::ZnccKernel kernel : kernels) {
        const pm::ZnccPeak got = pm::bestZncc(w, templ, kernel);
        EXPECT_EQ(got.at, want.at) << "window " << k.window_cols << "x" << k.window_rows << " trial " << trial
                                   << " kernel " << int(kernel);
        EXPECT_EQ(got.score, want.score) << "window " << k.window_cols << "x" << k.window_rows << " trial "
                                         << trial << " kernel " << int(kernel);
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 6 * 12 + 2);
  EXPECT_GT(ties, 3);  // the tie-breaking rule was exercised
}

TEST(ZnccPeak, MatchesMatchTemplateAndTheDefinition) {
  std::mt19937 rng(7);
  // The arrival rule's two searches (10x10 in 42x42 at half resolution, 21x21 in 25x25 at full
  // resolution) and shapes that hit the 16-placement blocks exactly, with and without a tail.
  const Case cases[] = {{42, 42, 10}, {25, 25, 21}, {41, 47, 10}, {30, 52, 21}, {12, 60, 5}};
  int decisive = 0;
  for (const Case& k : cases)
    for (int trial = 0; trial < 20; ++trial) {
      const cv::Mat w = texture(k.window_rows, k.window_cols, rng, 1.0 + 0.1 * trial);
      const cv::Mat t = texture(k.templ_size, k.templ_size, rng, 1.0 + 0.1 * trial).clone();
      const pm::ZnccPeak p = pm::bestZncc(w, pm::ZnccTemplate(t));
      cv::Mat res;
      cv::matchTemplate(w, t, res, cv::TM_CCOEFF_NORMED);
      double best = 0;
      cv::Point at;
      cv::minMaxLoc(res, nullptr, &best, nullptr, &at);
      ASSERT_GE(p.at.x, 0);
      ASSERT_GE(p.at.y, 0);
      ASSERT_LT(p.at.x, res.cols);
      ASSERT_LT(p.at.y, res.rows);
      EXPECT_NEAR(p.score, referenceZncc(w, t, p.at.x, p.at.y), 1e-5);
      EXPECT_NEAR(p.score, best, 1e-3);
      // No placement beats the chosen one by the definition.
      double runner_up = -2;
      for (int y = 0; y < res.rows; ++y)
        for (int x = 0; x < res.cols; ++x) {
          const double z = referenceZncc(w, t, x, y);
          EXPECT_LE(z, p.score + 1e-5) << "placement " << x << "," << y;
          if (cv::Point(x, y) != p.at) runner_up = std::max(runner_up, z);
        }
      if (p.score - runner_up > 1e-3) {
        ++decisive;
        EXPECT_EQ(p.at, at) << "window " << k.window_cols << "x" << k.window_rows << ", trial " << trial;
      }
    }
  EXPECT_GT(decisive, 50);  // the agreement check above ran on most cases
}

TEST(ZnccPeak, FindsAPlantedTemplateUnderGainAndOffset) {
  std::mt19937 rng(11);
  const cv::Mat w = texture(42, 42, rng, 1.5);
  const cv::Rect planted(23, 9, 10, 10);
  cv::Mat t;
  w(planted).convertTo(t, CV_8U, 0.6, 40.0);  // a lighting change: ZNCC is invariant to it
  const pm::ZnccPeak p = pm::bestZncc(w, pm::ZnccTemplate(t));
  EXPECT_EQ(p.at, planted.tl());
  EXPECT_GT(p.score, 0.99f);  // below 1 only by the rounding of the scaled grey levels
}

TEST(ZnccPeak, FlatTemplateAndFlatWindowAsMatchTemplate) {
  std::mt19937 rng(3);
  // A flat template: matchTemplate fills the result with 1, minMaxLoc takes the first placement.
  const pm::ZnccPeak flat = pm::bestZncc(texture(30, 30, rng, 1.0), pm::ZnccTemplate(cv::Mat(10, 10, CV_8U, cv::Scalar(90))));
  EXPECT_EQ(flat.at, cv::Point(0, 0));
  EXPECT_EQ(flat.score, 1.0f);
  // A flat window: every placement scores 0.
  const pm::ZnccPeak none = pm::bestZncc(cv::Mat(30, 30, CV_8U, cv::Scalar(200)), pm::ZnccTemplate(texture(10, 10, rng, 1.0)));
  EXPECT_EQ(none.at, cv::Point(0, 0));
  EXPECT_EQ(none.score, 0.0f);
}

}  // namespace
