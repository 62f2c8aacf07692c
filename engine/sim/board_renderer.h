#pragma once
// A small physically-plausible checkerboard renderer for the calibration sessions: every
// sample is a ray through the distorted camera model (PinholeCamera::ray) intersected with
// the board plane; 3x3 supersampling, Gaussian blur (lens + sensor) and grey-level noise.
// Optional corner jitter moves each imaged corner by a known random offset (to emulate a
// given corner localization noise, e.g. 0.3 px) while keeping the image a real rendering.

#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/camera.h"

namespace pm::sim {

struct BoardPattern {
  int cols = 9, rows = 6;   // inner corners; the board has (cols+1) x (rows+1) squares
  double square_m = 0.1;
  double margin_m = 0.05;   // white border around the squares
};

struct BoardRenderOptions {
  int supersampling = 3;
  double blur_sigma_px = 0.7;
  double noise_sigma_grey = 2.0;
  double black = 35, white = 215, background = 90;
};

// Rays of a camera's pixel-grid corners (x, y in -0.5 .. W-0.5), reused for every view.
class RayGrid {
 public:
  explicit RayGrid(const PinholeCamera& camera);
  // Ray (x/z, y/z) at a pixel position, bilinear between grid nodes (the distortion is
  // smooth: the interpolation error is far below 1e-4 px).
  cv::Vec2d at(double x, double y) const;
  const PinholeCamera& camera() const { return camera_; }

 private:
  PinholeCamera camera_;
  int nx_ = 0, ny_ = 0;
  std::vector<cv::Vec2d> rays_;
};

// `corner_offsets_board` (optional, cols*rows entries, board-plane metres): the pattern is
// warped so that corner k appears displaced by that offset. 8-bit grey image.
cv::Mat renderBoard(const RayGrid& rays, const BoardPattern& pattern,
                    const Eigen::Matrix3d& R_board_to_cam, const Eigen::Vector3d& t_board_to_cam,
                    const BoardRenderOptions& options, std::mt19937& rng,
                    const std::vector<Eigen::Vector2d>* corner_offsets_board = nullptr);

}  // namespace pm::sim
