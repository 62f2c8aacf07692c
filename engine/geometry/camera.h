#pragma once
// Pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
// Pixel convention is OpenCV's: the centre of the top-left pixel is (0, 0).

#include <vector>

#include "engine/geometry/types.h"

namespace pm {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  Mat3 K = Mat3::Identity();
  std::vector<double> distortion;  // OpenCV order; empty = no distortion

  // Camera-frame point to distorted pixel. Points with z <= 0 give NaN.
  Vec2 project(const Vec3& x_cam) const;
  // Camera-frame point to ideal (undistorted) pixel: K * x / z.
  Vec2 projectIdeal(const Vec3& x_cam) const;
  // Distorted pixel to ideal pixel (the pixel an undistorted camera with the same K sees).
  Vec2 undistort(const Vec2& pixel) const;
  Points2 undistort(const Points2& pixels) const;
  // Distorted pixel to a unit-depth ray direction (x/z, y/z, 1).
  Vec3 ray(const Vec2& pixel) const;

  bool hasDistortion() const;
  bool contains(const Vec2& pixel, double margin = 0.0) const;
};

}  // namespace pm
