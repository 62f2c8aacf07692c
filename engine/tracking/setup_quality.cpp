#include "engine/tracking/setup_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "engine/geometry/triangulation.h"
#include "engine/tracking/noise_scaled_options.h"

namespace pm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// sigma * sqrt((G^-1)_xx) of the window around p: G = sum of grad grad^T (central differences,
// grey per px). NaN outside the image or for a window without 2D structure.
double positionSigmaX(const cv::Mat& grey, const Vec2& p, int window_px, double sigma) {
  const int h = window_px / 2, cx = int(std::lround(p.x())), cy = int(std::lround(p.y()));
  if (!p.allFinite() || cx - h - 1 < 0 || cy - h - 1 < 0 || cx + h + 1 >= grey.cols || cy + h + 1 >= grey.rows)
    return kNaN;
  Eigen::Matrix2d G = Eigen::Matrix2d::Zero();
  for (int y = cy - h; y <= cy + h; ++y)
    for (int x = cx - h; x <= cx + h; ++x) {
      const double gx = 0.5 * (grey.at<uchar>(y, x + 1) - grey.at<uchar>(y, x - 1));
      const double gy = 0.5 * (grey.at<uchar>(y + 1, x) - grey.at<uchar>(y - 1, x));
      G += Eigen::Vector2d(gx, gy) * Eigen::Vector2d(gx, gy).transpose();
    }
  // The gradients are themselves noisy: their noise adds sigma^2 / 2 per pixel and axis to G's
  // diagonal; it is removed so that heavy noise does not pass for structure.
  G.diagonal().array() -= 0.5 * sigma * sigma * window_px * window_px;
  if (!(G.determinant() > 1e-9 * G.squaredNorm()) || !(G(0, 0) > 0) || !(G(1, 1) > 0)) return kNaN;
  return sigma * std::sqrt(G.inverse()(0, 0));
}

}  // namespace

int SetupQuality::weakCount() const {
  int n = 0;
  for (bool w : weak) n += w;
  return n;
}

SetupQuality assessSetupQuality(const InitializationData& d, const StereoRig& rig, const SetupQualityOptions& o,
                                std::vector<SupervisionEvent>& events) {
  SetupQuality q;
  q.blur_sigma_px = d.setup_blur_sigma_px;
  const int margin = 24;  // ImageNoiseOptions::roi_margin_px: the panel around the MFs
  q.noise_left_grey = mfRegionNoiseSigma(d.init_left, d.mf_left, margin);
  q.noise_right_grey = mfRegionNoiseSigma(d.init_right, d.mf_right, margin);
  const size_t n = d.mf_left.size();
  q.view_sigma_left_px.assign(n, kNaN);
  q.view_sigma_right_px.assign(n, kNaN);
  q.depth_sigma_mm.assign(n, kNaN);
  q.weak.assign(n, false);
  for (size_t i = 0; i < n && i < d.mf_right.size(); ++i) {
    const double sl = positionSigmaX(d.init_left, d.mf_left[i], o.window_px, q.noise_left_grey);
    const double sr = positionSigmaX(d.init_right, d.mf_right[i], o.window_px, q.noise_right_grey);
    q.view_sigma_left_px[i] = sl;
    q.view_sigma_right_px[i] = sr;
    // Depth per px of disparity at this MF: the triangulation moved by one ideal pixel in CamR x.
    const Vec2 il = rig.left.undistort(d.mf_left[i]), ir = rig.right.undistort(d.mf_right[i]);
    auto a = triangulateLinear(rig, il, ir), b = triangulateLinear(rig, il, ir + Vec2(1.0, 0.0));
    if (a && b && std::isfinite(sl) && std::isfinite(sr))
      q.depth_sigma_mm[i] = 1e3 * std::abs(b->z() - a->z()) * std::hypot(sl, sr);
    q.weak[i] = !(q.depth_sigma_mm[i] <= o.weak_depth_sigma_mm);
    if (q.weak[i]) {
      char detail[160];
      std::snprintf(detail, sizeof detail,
                    "weakly determined: the noise predicts %.1f mm of depth error (%.2f / %.2f px in x, CamL / CamR)",
                    q.depth_sigma_mm[i], sl, sr);
      events.push_back({"setup_mf_weak", View::Right, int(i), detail});
    }
  }
  const double noise = std::max(q.noise_left_grey, q.noise_right_grey);
  char detail[240];
  q.noise_warning = noise > o.noise_warning_sigma_grey;
  if (q.noise_warning)
    std::snprintf(detail, sizeof detail,
                  "warning: heavy sensor noise, %.2f grey (CamL %.2f, CamR %.2f) above the %.2f the estimator's "
                  "thresholds hold for; %d of %zu MFs weakly determined: verify them, or set up on quieter frames",
                  noise, q.noise_left_grey, q.noise_right_grey, o.noise_warning_sigma_grey, q.weakCount(), n);
  else
    std::snprintf(detail, sizeof detail, "%.2f grey (CamL %.2f, CamR %.2f); %d of %zu MFs weakly determined", noise,
                  q.noise_left_grey, q.noise_right_grey, q.weakCount(), n);
  events.push_back({"setup_image_noise", View::Left, -1, detail});
  return q;
}

}  // namespace pm
