#include "engine/tracking/vnc_matcher.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace pm {
namespace {

cv::Mat window(const cv::Mat& grey, const Vec2& c, int size) {
  cv::Mat w;
  cv::getRectSubPix(grey, cv::Size(size, size), cv::Point2f(float(c.x()), float(c.y())), w, CV_32F);
  return w;
}

cv::Mat maskOf(const cv::Mat& w) {
  const double mean = cv::mean(w)[0];
  cv::Mat m;
  cv::compare(w, mean, m, cv::CMP_LE);  // above the mean -> 0, the others -> 1
  return m / 255;
}

double vnc(const cv::Mat& a, const cv::Mat& b) {
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  if (sa[0] < 1e-6 || sb[0] < 1e-6) return -1.0;  // a flat window correlates with nothing
  const double cov = cv::mean((a - ma[0]).mul(b - mb[0]))[0];
  return cov / (sa[0] * sb[0]);
}

// Vertex offset of the parabola through (-1, a), (0, b), (1, c), clamped to +-0.5.
double parabola(double a, double b, double c) {
  const double den = a - 2 * b + c;
  if (std::abs(den) < 1e-12) return 0.0;
  return std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
}

}  // namespace

cv::Mat blockTruncationMask(const cv::Mat& grey, const Vec2& centre, int size) {
  return maskOf(window(grey, centre, size));
}

VncMatch matchVnc(const cv::Mat& reference, const Vec2& reference_mf, const cv::Mat& current,
                  const Vec2& drifted_mf, const VncOptions& o) {
  VncMatch m;
  m.position = drifted_mf;
  const int W = o.mask_window_px, S = o.search_px, h = S / 2;
  // A position that is not finite or lies far off the image has no window to compare
  // (cv::getRectSubPix overflows on it): not found.
  auto usable = [&](const cv::Mat& img, const Vec2& p) {
    return p.allFinite() && p.x() > -W - S && p.y() > -W - S && p.x() < img.cols + W + S && p.y() < img.rows + W + S;
  };
  if (!usable(reference, reference_mf) || !usable(current, drifted_mf)) return m;
  const cv::Mat ref = window(reference, reference_mf, W);
  const cv::Mat ref_mask = maskOf(ref);
  std::vector<double> score(size_t(S) * S, -1.0);
  int best = -1;
  for (int dy = -h; dy <= h; ++dy)
    for (int dx = -h; dx <= h; ++dx) {
      const int k = (dy + h) * S + (dx + h);
      const cv::Mat cand = window(current, drifted_mf + Vec2(dx, dy), W);
      score[k] = vnc(ref, cand);
      if (dx == 0 && dy == 0) m.hamming_before = cv::countNonZero(maskOf(cand) != ref_mask);
      if (best < 0 || score[k] > score[best]) best = k;
    }
  const int bx = best % S - h, by = best / S - h;
  m.score = score[best];
  Vec2 sub(0, 0);
  if (bx > -h && bx < h) sub.x() = parabola(score[best - 1], score[best], score[best + 1]);
  if (by > -h && by < h) sub.y() = parabola(score[best - S], score[best], score[best + S]);
  m.position = drifted_mf + Vec2(bx, by) + sub;
  m.hamming_after = cv::countNonZero(maskOf(window(current, m.position, W)) != ref_mask);
  m.found = m.score > o.min_score;
  return m;
}

}  // namespace pm
