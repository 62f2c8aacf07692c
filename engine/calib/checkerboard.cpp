#include "engine/calib/checkerboard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pm::calib {

Expected<BoardSpec> parseBoardSpec(const std::string& text, double square_m) {
  BoardSpec b;
  char x = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &b.cols, &x, &b.rows, &extra) != 3 ||
      (x != 'x' && x != 'X') || b.cols < 2 || b.rows < 2)
    return makeError("board '" + text + "': expected COLSxROWS inner corners, e.g. 9x6");
  if (b.cols == b.rows)
    return makeError("board '" + text +
                     "': a square board is ambiguous under rotation; use one with cols != rows");
  if (!(square_m > 0) || !std::isfinite(square_m))
    return makeError("board square size must be a positive length in metres");
  b.square_m = square_m;
  return b;
}

std::vector<cv::Point3f> boardModelPoints(const BoardSpec& board) {
  std::vector<cv::Point3f> pts;
  pts.reserve(board.cornerCount());
  for (int r = 0; r < board.rows; ++r)
    for (int c = 0; c < board.cols; ++c)
      pts.emplace_back(float(c * board.square_m), float(r * board.square_m), 0.f);
  return pts;
}

namespace {

// Smallest distance between neighbouring corners of the grid, in pixels.
double smallestSquarePx(const std::vector<cv::Point2f>& c, const BoardSpec& b) {
  double best = 1e9;
  for (int r = 0; r < b.rows; ++r)
    for (int k = 0; k < b.cols; ++k) {
      const auto& p = c[r * b.cols + k];
      if (k + 1 < b.cols) best = std::min(best, double(cv::norm(p - c[r * b.cols + k + 1])));
      if (r + 1 < b.rows) best = std::min(best, double(cv::norm(p - c[(r + 1) * b.cols + k])));
    }
  return best;
}

bool findCorners(const cv::Mat& grey, const BoardSpec& b, bool upscale,
                 std::vector<cv::Point2f>& corners) {
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  const cv::Size pattern(b.cols, b.rows);
  if (cv::findChessboardCorners(grey, pattern, corners, flags)) return true;
  if (!upscale) return false;
  cv::Mat big;
  cv::resize(grey, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
  if (!cv::findChessboardCorners(big, pattern, corners, flags)) return false;
  for (auto& p : corners) p = (p - cv::Point2f(0.5f, 0.5f)) * 0.5f;  // x_big = 2x + 0.5
  return true;
}

}  // namespace

Expected<BoardDetection> detectCheckerboard(const cv::Mat& grey_in, const BoardSpec& board,
                                            const std::string& source,
                                            const CornerDetectionOptions& o) {
  if (grey_in.empty()) return makeError(source + ": empty image");
  cv::Mat grey = grey_in;
  if (grey.channels() == 3) cv::cvtColor(grey_in, grey, cv::COLOR_BGR2GRAY);
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  BoardDetection d;
  d.source = source;
  d.image_size = grey.size();
  if (!findCorners(grey, board, o.try_upscaled, d.corners))
    return makeError(source + ": no " + std::to_string(board.cols) + "x" +
                     std::to_string(board.rows) + " checkerboard found");
  const double square_px = smallestSquarePx(d.corners, board);
  const int half = std::clamp(int(std::floor(o.half_window_fraction_of_square * square_px)),
                              o.min_half_window, o.max_half_window);
  cv::cornerSubPix(grey, d.corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    o.max_iterations, o.epsilon_px));
  const auto& first = d.corners.front();
  const auto& last = d.corners.back();
  if (first.x + first.y > last.x + last.y) std::reverse(d.corners.begin(), d.corners.end());
  return d;
}

Expected<BoardDetection> detectCheckerboardInFile(const std::string& path, const BoardSpec& board,
                                                  const CornerDetectionOptions& options) {
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) return makeError(path + ": cannot read the image (missing or not an image)");
  return detectCheckerboard(grey, board, path, options);
}

}  // namespace pm::calib
