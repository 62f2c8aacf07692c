#include "image_measures.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace pm::simtest {

std::vector<Vec2> shiTomasiCorners(const cv::Mat& grey) {
  std::vector<cv::Point2f> pts;
  cv::goodFeaturesToTrack(grey, pts, 500, 0.02, 9);
  if (!pts.empty())
    cv::cornerSubPix(grey, pts, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  std::vector<Vec2> out;
  for (const auto& p : pts) out.emplace_back(p.x, p.y);
  return out;
}

double nearestDistance(const std::vector<Vec2>& corners, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : corners) best = std::min(best, (c - p).norm());
  return best;
}

double cornerContrast(const cv::Mat& grey, const Vec2& p) {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  const cv::Rect r = cv::Rect(x - 7, y - 7, 15, 15) & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat win = grey(r).clone(), bin;
  const double thr = cv::threshold(win, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  double hi = 0, lo = 0;
  int nh = 0, nl = 0;
  for (int j = 0; j < win.rows; ++j)
    for (int i = 0; i < win.cols; ++i) {
      const double v = win.at<uint8_t>(j, i);
      if (v > thr) hi += v, ++nh;
      else lo += v, ++nl;
    }
  return (nh && nl) ? hi / nh - lo / nl : 0.0;
}

double windowStdDev(const cv::Mat& grey, const Vec2& p, int rad) {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  cv::Scalar mean, sd;
  cv::meanStdDev(grey(cv::Rect(x - rad, y - rad, 2 * rad + 1, 2 * rad + 1) & cv::Rect(0, 0, grey.cols, grey.rows)), mean, sd);
  return sd[0];
}

}  // namespace pm::simtest
