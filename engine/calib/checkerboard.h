#pragma once
// Checkerboard targets: the board description, its model points and corner detection with
// sub-pixel refinement (OpenCV's findChessboardCorners + cornerSubPix; thesis 6.2.1).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"

namespace pm::calib {

// A board with cols x rows INNER corners and square side `square_m` (metres).
struct BoardSpec {
  int cols = 9;
  int rows = 6;
  double square_m = 0.025;
  int cornerCount() const { return cols * rows; }
};

// "9x6" -> cols 9, rows 6. `square_m` must be > 0.
Expected<BoardSpec> parseBoardSpec(const std::string& text, double square_m);

// Model corners in the board frame (z = 0), row-major: corner (c, r) at (c*s, r*s, 0).
std::vector<cv::Point3f> boardModelPoints(const BoardSpec& board);

struct CornerDetectionOptions {
  // cornerSubPix half-window. OpenCV's stereo_calib sample uses a fixed 11x11 window; ours
  // scales with the imaged square (40 % of the smallest square side seen, clamped), so the
  // window spans as much of the edges as possible without reaching the neighbouring corners.
  int min_half_window = 3;
  int max_half_window = 11;   // the stereo_calib sample's fixed cv::Size(11, 11)
  double half_window_fraction_of_square = 0.4;  // of the smallest imaged square side, px
  // cv::cornerSubPix termination (not in the thesis, not tuned): this many iterations or a step
  // below epsilon_px (the stereo_calib sample: 30, 0.01 px).
  int max_iterations = 100;
  double epsilon_px = 1e-4;  // px: a corner step below this ends cornerSubPix
  bool try_upscaled = true;  // retry at 2x when the board is not found (small boards)
};

struct BoardDetection {
  std::string source;                   // file name or "view N", for reports and errors
  cv::Size image_size;
  std::vector<cv::Point2f> corners;     // cornerCount() refined corners, canonical order
};

// Detects and refines the corners in a grey image. Returns an error naming `source` when no
// complete board is found. The order is canonical: reversed when needed so that the first
// corner lies up-left of the last one (x + y smaller), which makes the orders of two views
// of a stereo pair agree.
Expected<BoardDetection> detectCheckerboard(const cv::Mat& grey, const BoardSpec& board,
                                            const std::string& source,
                                            const CornerDetectionOptions& options = {});

// Reads `path` (any format imgcodecs reads) and detects the board in it.
Expected<BoardDetection> detectCheckerboardInFile(const std::string& path, const BoardSpec& board,
                                                  const CornerDetectionOptions& options = {});

}  // namespace pm::calib
