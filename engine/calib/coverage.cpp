#include "engine/calib/coverage.h"

#include <opencv2/imgproc.hpp>

namespace pm::calib {

Coverage imageCoverage(const std::vector<std::vector<cv::Point2f>>& views, cv::Size image,
                       int grid_cols, int grid_rows) {
  Coverage c;
  c.grid_cols = grid_cols;
  c.grid_rows = grid_rows;
  if (image.area() <= 0 || views.empty()) return c;
  // A quarter-resolution mask is plenty for a fraction reported with two digits.
  const double s = 0.25;
  cv::Mat mask = cv::Mat::zeros(std::max(1, int(image.height * s)), std::max(1, int(image.width * s)), CV_8U);
  std::vector<std::vector<char>> cell(grid_rows, std::vector<char>(grid_cols, 0));
  for (const auto& v : views) {
    if (v.size() < 3) continue;
    std::vector<cv::Point2f> hull;
    cv::convexHull(v, hull);
    std::vector<cv::Point> poly;
    for (const auto& p : hull) poly.emplace_back(int(p.x * s + 0.5), int(p.y * s + 0.5));
    cv::fillConvexPoly(mask, poly, cv::Scalar(255));
    for (const auto& p : v) {
      const int gx = int(p.x / image.width * grid_cols), gy = int(p.y / image.height * grid_rows);
      if (gx >= 0 && gy >= 0 && gx < grid_cols && gy < grid_rows) cell[gy][gx] = 1;
    }
  }
  c.hull_fraction = double(cv::countNonZero(mask)) / double(mask.total());
  int n = 0;
  for (const auto& row : cell)
    for (char x : row) n += x;
  c.cell_fraction = double(n) / double(grid_cols * grid_rows);
  return c;
}

}  // namespace pm::calib
