#pragma once
// Renders what one calibrated camera sees. Every pixel's ray comes from PinholeCamera::ray of
// that (distorted) pixel, so the images obey the calibration exactly, lens distortion included:
// a scene point X appears at camera.project(X). Pixels whose centre ray and neighbours hit the
// same surface with similar shade take one sample; others are supersampled on a jittered
// stratified 12x12 grid (anti-aliased edges, corners kept where the geometry puts them). The
// static background is rendered once and reused behind the moving objects.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/camera.h"
#include "engine/sim/ray_scene.h"
#include "engine/sim/shading.h"

namespace pm::sim {

struct RenderOptions {
  // n x n samples in pixels that need them, one per cell of an n x n grid, each jittered within
  // its cell by a hash of (pixel, cell). A pixel is the integral of the irradiance over its area;
  // a regular grid estimates it with an error that is the same in every pixel an edge of a given
  // slope crosses (0, 45, 90 deg: the door's bevel edges and mitres), so it shifts whole edges
  // by up to 1/(2n) px, differently in each view. cornerSubPix's x-disparity error on the door's
  // 8 window MFs, noise-free, against truth (tests/engine/sim/test_corner_rendering.cpp):
  // regular 4x4 (the former default) 0.132 px RMS, regular 8x8 0.083, regular 16x16 0.044
  // (converged: 32x32 gives 0.044 too, cornerSubPix's own bias); jittered 8x8 0.065, 10x10 0.056,
  // 12x12 0.043. 12x12 is the smallest jittered grid at the converged figure.
  int supersample = 12;
  bool jitter = true;
  // The static background (rendered once per view, then shown where moving objects are not):
  // its texture edges carry no MF (the panel's silhouette against it is drawn in the moving
  // objects' pass, at `supersample`), so it keeps the cheaper 4x4 grid.
  int background_supersample = 4;
  float aa_threshold = 3.0f;    // grey-level difference to a neighbour that triggers supersampling
  int threads = 2;              // rows are split over threads; results do not depend on it
};

struct RenderedView {
  cv::Mat radiance;  // CV_32F grey levels before blur and noise
  cv::Mat mask;      // CV_8U, 255 where an occluder is the nearest surface at the pixel centre
};

class ViewRenderer {
 public:
  // `camera_to_world` maps camera coordinates into the world (CamR for the SSPME).
  ViewRenderer(const PinholeCamera& camera, const RigidTransform& camera_to_world,
               const std::vector<Object>& background, const Lighting& background_light,
               const RenderOptions& options);

  RenderedView render(const std::vector<Object>& dynamic, const Lighting& light,
                      const ReflectancePatch& patch) const;

  // Static background only (scaled by `gain`).
  cv::Mat background(float gain) const { return background_ * gain; }
  Ray pixelRay(double x, double y) const;
  const PinholeCamera& camera() const { return camera_; }
  const RigidTransform& cameraToWorld() const { return camera_to_world_; }

 private:
  PinholeCamera camera_;
  RigidTransform camera_to_world_;
  RenderOptions options_;
  std::vector<V3> centre_dirs_;  // world ray direction of each pixel centre
  V3 origin_;
  cv::Mat background_;           // CV_32F, nominal lighting
};

// Blur (defocus), sensor noise (read + shot, sigma `noise_sigma` at grey 128) from a
// counter-based hash of (noise_key, pixel), rounding and clamping to 8 bits.
cv::Mat finishImage(const cv::Mat& radiance, double blur_sigma, double noise_sigma, uint64_t noise_key);

}  // namespace pm::sim
