#include "engine/tracking/mf_local_search.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pm {
namespace {

// Sub-pixel offset of a 1D peak from three samples (parabola through them), in [-0.5, 0.5].
double parabolaPeak(double a, double b, double c) {
  const double den = a - 2.0 * b + c;
  if (std::abs(den) < 1e-12) return 0.0;
  const double d = 0.5 * (a - c) / den;
  return std::clamp(d, -0.5, 0.5);
}

}  // namespace

LocalMatches localSearch(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& init_mfs,
                         const Mat3& H, const LocalSearchParams& p,
                         const std::function<bool(int, const Vec2&)>& allowed) {
  const int n = static_cast<int>(init_mfs.size());
  const int h = p.patch_px / 2, R = std::max(1, p.radius_px), side = 2 * h + 1;
  LocalMatches out;
  out.points.resize(n);
  out.valid.assign(n, false);
  out.score.assign(n, -1.0);
  const cv::Rect image(0, 0, cur.cols, cur.rows);
  for (int i = 0; i < n; ++i) {
    const Vec2 pred = (H * init_mfs[i].homogeneous()).hnormalized();
    out.points[i] = pred;
    if (!std::isfinite(pred.x()) || !std::isfinite(pred.y())) continue;
    const int cx = static_cast<int>(std::lround(pred.x())), cy = static_cast<int>(std::lround(pred.y()));
    const cv::Rect area(cx - h - R, cy - h - R, side + 2 * R, side + 2 * R);
    if ((area & image) != area) continue;  // the window leaves the image: no match
    // Template: the init frame warped by H into the side x side patch centred on (cx, cy).
    Mat3 T = Mat3::Identity();
    T(0, 2) = -(cx - h);
    T(1, 2) = -(cy - h);
    const Mat3 M = T * H;
    cv::Mat Mcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Mcv.at<double>(r, c) = M(r, c);
    cv::Mat tpl;
    cv::warpPerspective(init, tpl, Mcv, cv::Size(side, side), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Scalar mean, sd;
    cv::meanStdDev(tpl, mean, sd);
    if (sd[0] < p.min_contrast) continue;  // nothing to correlate (ZNCC undefined)
    cv::Mat score;
    cv::matchTemplate(cur(area), tpl, score, cv::TM_CCOEFF_NORMED);  // (2R+1)^2, offset -R..R
    // The MF sits at pred - (cx, cy) inside the template; offset d moves it to pred + d.
    if (allowed) {
      for (int y = 0; y < score.rows; ++y)
        for (int x = 0; x < score.cols; ++x)
          if (!allowed(i, pred + Vec2(x - R, y - R))) score.at<float>(y, x) = -2.0f;
    }
    double mx;
    cv::Point loc;
    cv::minMaxLoc(score, nullptr, &mx, nullptr, &loc);
    // Ambiguity: another local maximum within `ambiguity` of the best is an equally good
    // match (a neighbouring corner of the same shape); the one nearest the prediction wins.
    if (p.ambiguity > 0) {
      int best_d2 = (loc.x - R) * (loc.x - R) + (loc.y - R) * (loc.y - R);
      for (int y = 1; y + 1 < score.rows; ++y)
        for (int x = 1; x + 1 < score.cols; ++x) {
          const float v = score.at<float>(y, x);
          if (v < mx - p.ambiguity || v < p.min_score) continue;
          bool peak = true;
          for (int dy = -1; dy <= 1 && peak; ++dy)
            for (int dx = -1; dx <= 1 && peak; ++dx)
              if ((dx || dy) && score.at<float>(y + dy, x + dx) > v) peak = false;
          const int d2 = (x - R) * (x - R) + (y - R) * (y - R);
          if (peak && d2 < best_d2) { best_d2 = d2; loc = {x, y}; }
        }
      mx = score.at<float>(loc.y, loc.x);
    }
    out.score[i] = mx;
    if (mx < p.min_score) continue;
    double sx = 0, sy = 0;
    auto at = [&](int x, int y) { return static_cast<double>(score.at<float>(y, x)); };
    if (loc.x > 0 && loc.x < score.cols - 1 && at(loc.x - 1, loc.y) > -2 && at(loc.x + 1, loc.y) > -2)
      sx = parabolaPeak(at(loc.x - 1, loc.y), mx, at(loc.x + 1, loc.y));
    if (loc.y > 0 && loc.y < score.rows - 1 && at(loc.x, loc.y - 1) > -2 && at(loc.x, loc.y + 1) > -2)
      sy = parabolaPeak(at(loc.x, loc.y - 1), mx, at(loc.x, loc.y + 1));
    out.points[i] = pred + Vec2(loc.x - R + sx, loc.y - R + sy);
    out.valid[i] = true;
  }
  return out;
}

}  // namespace pm
