// bestZncc (engine/tracking/zncc_peak.h, used by the arrival rule) against cv::matchTemplate(TM_CCOEFF_NORMED) +
// cv::minMaxLoc, which it replaces, and against a double-precision ZNCC computed from its
// definition. matchTemplate correlates by a float DFT, so its scores carry errors of up to a few
// 1e-4 (measured on the simulator datasets); bestZncc's cross-correlation is exact, so it is held
// to the double reference at 1e-5 and to matchTemplate at 1e-3, and its placement must be
// matchTemplate's whenever the best score leads the runner-up by more than that error.

#include <cmath>
#include <random>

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
