#include "engine/sim/board_renderer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pm::sim {

RayGrid::RayGrid(const PinholeCamera& camera) : camera_(camera) {
  nx_ = camera.width + 1;
  ny_ = camera.height + 1;
  rays_.resize(size_t(nx_) * size_t(ny_));
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const Vec3 r = camera.ray(Vec2(i - 0.5, j - 0.5));
      rays_[size_t(j) * size_t(nx_) + size_t(i)] = cv::Vec2d(r.x(), r.y());
    }
}

cv::Vec2d RayGrid::at(double x, double y) const {
  const double gx = std::clamp(x + 0.5, 0.0, double(nx_ - 1) - 1e-9);
  const double gy = std::clamp(y + 0.5, 0.0, double(ny_ - 1) - 1e-9);
  const int i = int(gx), j = int(gy);
  const double fx = gx - i, fy = gy - j;
  const auto& a = rays_[size_t(j) * size_t(nx_) + size_t(i)];
  const auto& b = rays_[size_t(j) * size_t(nx_) + size_t(i + 1)];
  const auto& c = rays_[size_t(j + 1) * size_t(nx_) + size_t(i)];
  const auto& d = rays_[size_t(j + 1) * size_t(nx_) + size_t(i + 1)];
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

namespace {

// Bilinear interpolation of the corner offsets over the inner-corner grid, clamped outside.
Eigen::Vector2d offsetAt(const BoardPattern& p, const std::vector<Eigen::Vector2d>& off, double u,
                         double v) {
  const double gu = std::clamp(u / p.square_m, 0.0, double(p.cols - 1) - 1e-9);
  const double gv = std::clamp(v / p.square_m, 0.0, double(p.rows - 1) - 1e-9);
  const int c = int(gu), r = int(gv);
  const double fu = gu - c, fv = gv - r;
  auto at = [&](int cc, int rr) { return off[size_t(rr * p.cols + cc)]; };
  return (at(c, r) * (1 - fu) + at(c + 1, r) * fu) * (1 - fv) +
         (at(c, r + 1) * (1 - fu) + at(c + 1, r + 1) * fu) * fv;
}

}  // namespace

cv::Mat renderBoard(const RayGrid& rays, const BoardPattern& p, const Eigen::Matrix3d& R,
                    const Eigen::Vector3d& t, const BoardRenderOptions& o, std::mt19937& rng,
                    const std::vector<Eigen::Vector2d>* offsets) {
  const int W = rays.camera().width, H = rays.camera().height, S = std::max(1, o.supersampling);
  const Eigen::Vector3d n = R.col(2);
  const double nt = n.dot(t);
  const Eigen::Matrix3d Rt = R.transpose();
  const double u_lo = -p.square_m, u_hi = p.cols * p.square_m;
  const double v_lo = -p.square_m, v_hi = p.rows * p.square_m;
  cv::Mat img(H, W, CV_32F);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double sum = 0;
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const double px = x - 0.5 + (sx + 0.5) / S, py = y - 0.5 + (sy + 0.5) / S;
          const cv::Vec2d r = rays.at(px, py);
          const Eigen::Vector3d ray(r[0], r[1], 1.0);
          const double den = n.dot(ray);
          double value = o.background;
          if (std::abs(den) > 1e-12) {
            const double lambda = nt / den;
            if (lambda > 0) {
              const Eigen::Vector3d q = Rt * (lambda * ray - t);
              double u = q.x(), v = q.y();
              if (offsets) {
                const Eigen::Vector2d d = offsetAt(p, *offsets, u, v);
                u -= d.x();
                v -= d.y();
              }
              if (u >= u_lo - p.margin_m && u <= u_hi + p.margin_m && v >= v_lo - p.margin_m &&
                  v <= v_hi + p.margin_m) {
                value = o.white;
                if (u >= u_lo && u < u_hi && v >= v_lo && v < v_hi) {
                  const long iu = long(std::floor(u / p.square_m)), iv = long(std::floor(v / p.square_m));
                  if (((iu + iv) & 1) == 0) value = o.black;
                }
              }
            }
          }
          sum += value;
        }
      img.at<float>(y, x) = float(sum / (S * S));
    }
  if (o.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), o.blur_sigma_px);
  if (o.noise_sigma_grey > 0) {
    std::normal_distribution<float> noise(0.f, float(o.noise_sigma_grey));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) img.at<float>(y, x) += noise(rng);
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

}  // namespace pm::sim
