#include "engine/tracking/lk_registration.h"

#include <opencv2/video/tracking.hpp>

namespace pm {

LkMatches trackLk(const cv::Mat& from, const cv::Mat& to, const std::vector<Vec2>& from_points,
                  const LkOptions& o, const std::vector<Vec2>& guess) {
  const size_t n = from_points.size();
  LkMatches out{std::vector<Vec2>(n, Vec2::Zero()), std::vector<bool>(n, false),
                std::vector<double>(n, 0.0)};
  if (n == 0) return out;
  std::vector<cv::Point2f> p0(n), p1(n);
  for (size_t i = 0; i < n; ++i) {
    p0[i] = cv::Point2f(static_cast<float>(from_points[i].x()), static_cast<float>(from_points[i].y()));
    p1[i] = guess.size() == n ? cv::Point2f(static_cast<float>(guess[i].x()), static_cast<float>(guess[i].y()))
                              : p0[i];
  }
  std::vector<uchar> status;
  std::vector<float> err;
  const int flags = guess.size() == n ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
  // "A depth of 7" = the base image plus 6 reduced levels.
  cv::calcOpticalFlowPyrLK(from, to, p0, p1, status, err, cv::Size(o.window_px, o.window_px),
                           o.pyramid_levels - 1,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                            o.max_iterations, o.epsilon),
                           flags);
  const double area = static_cast<double>(o.window_px) * o.window_px;
  const cv::Rect image(0, 0, to.cols, to.rows);
  for (size_t i = 0; i < n; ++i) {
    out.points[i] = Vec2(p1[i].x, p1[i].y);
    out.residual[i] = static_cast<double>(err[i]) * area;
    out.valid[i] = status[i] != 0 && image.contains(cv::Point(cvRound(p1[i].x), cvRound(p1[i].y))) &&
                   out.residual[i] <= o.residual_max;
  }
  return out;
}

}  // namespace pm
