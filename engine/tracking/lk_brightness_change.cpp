#include "engine/tracking/lk_brightness_change.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace pm {
namespace {

// Bilinear sample of a CV_8UC1 image, clamped to the image.
double sample(const cv::Mat& image, double x, double y) {
  x = std::clamp(x, 0.0, double(image.cols - 1));
  y = std::clamp(y, 0.0, double(image.rows - 1));
  const int x0 = std::min(int(x), image.cols - 2), y0 = std::min(int(y), image.rows - 2);
  const double ax = x - x0, ay = y - y0;
  const uchar* r0 = image.ptr<uchar>(y0);
  const uchar* r1 = image.ptr<uchar>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

// The photometric term of the window model: C(p + x_k) = T_k, T_k + a, or a * T_k.
enum class Photometric { None, Offset, Gain };

struct Fit {
  Vec2 p;
  double a = 0;        // the offset, or the gain
  double var_a = 0;    // its variance per unit residual variance ([H^-1]_aa)
  double ssd = 0, sad = 0;
  bool ok = false;
};

// `current` around p on a (2 half + 3)^2 grid: the window plus one pixel for central differences.
class WindowSampler {
 public:
  WindowSampler(const cv::Mat& current, int half) : c_(current), half_(half), m_(2 * half + 3) {
    s_.resize(size_t(m_ * m_));
  }
  void at(const Vec2& p) {
    for (int j = 0; j < m_; ++j)
      for (int i = 0; i < m_; ++i) s_[size_t(j * m_ + i)] = sample(c_, p.x() + i - half_ - 1, p.y() + j - half_ - 1);
  }
  // Window pixel (i, j), 0 <= i, j < 2 half + 1, and its gradient.
  double v(int i, int j) const { return s_[idx(i, j)]; }
  double gx(int i, int j) const { return 0.5 * (s_[idx(i, j) + 1] - s_[idx(i, j) - 1]); }
  double gy(int i, int j) const { return 0.5 * (s_[idx(i, j) + size_t(m_)] - s_[idx(i, j) - size_t(m_)]); }

 private:
  size_t idx(int i, int j) const { return size_t((j + 1) * m_ + i + 1); }
  const cv::Mat& c_;
  int half_, m_;
  std::vector<double> s_;
};

double model(Photometric m, double a, double t) {
  return m == Photometric::Gain ? a * t : (m == Photometric::Offset ? t + a : t);
}

// The photometric parameter's optimum at a fixed shift (linear least squares).
double bestA(const WindowSampler& w, const std::vector<double>& t, int n, Photometric m) {
  double num = 0, den = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double c = w.v(i, j), tk = t[size_t(j * n + i)];
      if (m == Photometric::Offset) num += c - tk, den += 1;
      else num += c * tk, den += tk * tk;
    }
  return den > 0 ? num / den : (m == Photometric::Gain ? 1.0 : 0.0);
}

// Forward-additive Gauss-Newton on sum_k (C(p + x_k) - model(T_k))^2 over the shift and the
// photometric parameter, if any.
Fit fit(const cv::Mat& current, const std::vector<double>& t, int half, Vec2 p, Photometric m,
        const TrackingLkOptions& o) {
  const int n = 2 * half + 1;
  WindowSampler w(current, half);
  Fit out;
  double a = m == Photometric::Gain ? 1.0 : 0.0;
  if (m != Photometric::None) {
    w.at(p);
    a = bestA(w, t, n, m);
  }
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int it = 0; it <= o.max_iterations; ++it) {
    w.at(p);
    H.setZero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double tk = t[size_t(j * n + i)];
        const Eigen::Vector3d J(w.gx(i, j), w.gy(i, j), m == Photometric::Gain ? -tk : -1.0);
        const double r = w.v(i, j) - model(m, a, tk);
        H += J * J.transpose();
        b += J * r;
      }
    if (it == o.max_iterations) break;  // H at the final estimate, for the variance
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();
    if (m == Photometric::None) {
      const Eigen::Matrix2d H2 = H.topLeftCorner<2, 2>();
      if (!(H2(0, 0) > 0) || !(H2.determinant() > 0)) return out;
      delta.head<2>() = -H2.inverse() * b.head<2>();
    } else {
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().array() > 0).all()) return out;
      delta = -ldlt.solve(b);
    }
    if (!delta.allFinite()) return out;
    p += delta.head<2>();
    a += delta.z();
    if (delta.head<2>().norm() < o.epsilon_px) it = o.max_iterations - 1;  // one more pass for H
  }
  if (m != Photometric::None) {
    a = bestA(w, t, n, m);  // exact at the final shift
    const Eigen::Matrix3d Hi = H.inverse();
    out.var_a = Hi(2, 2);
    if (!std::isfinite(out.var_a) || out.var_a <= 0) return out;
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double r = w.v(i, j) - model(m, a, t[size_t(j * n + i)]);
      out.ssd += r * r;
      out.sad += std::abs(r);
    }
  out.p = p;
  out.a = a;
  out.ok = p.allFinite();
  return out;
}

}  // namespace

BrightnessChange fitBrightnessChange(const cv::Mat& previous, const cv::Mat& current,
                                     const Vec2& from, const Vec2& lk_position,
                                     const TrackingLkOptions& options) {
  BrightnessChange out;
  out.position = lk_position;
  const int half = options.window_px / 2, n = 2 * half + 1;
  // Without a photometric change each pixel's residual is the difference of two noisy samples
  // (variance 2 sigma^2), and the SSD drop of one more linear parameter is 2 sigma^2 chi2(1).
  const double var_r = 2.0 * options.noise_sigma_grey * options.noise_sigma_grey;
  out.threshold = options.brightness_change_chi2 * var_r;
  if (previous.empty() || current.empty() || previous.cols < 2 || previous.rows < 2 ||
      current.cols < 2 || current.rows < 2 || !from.allFinite() || !lk_position.allFinite())
    return out;
  std::vector<double> t(size_t(n * n));
  double mean_t = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      t[size_t(j * n + i)] = sample(previous, from.x() + i - half, from.y() + j - half);
      mean_t += t[size_t(j * n + i)] / double(n * n);
    }
  const Fit shift = fit(current, t, half, lk_position, Photometric::None, options);
  const Fit offset = fit(current, t, half, lk_position, Photometric::Offset, options);
  const Fit gain = fit(current, t, half, lk_position, Photometric::Gain, options);
  if (!shift.ok || (!offset.ok && !gain.ok)) return out;
  const bool use_gain = gain.ok && (!offset.ok || gain.ssd < offset.ssd);
  const Fit& best = use_gain ? gain : offset;
  out.gain = use_gain ? best.a : 1.0;
  out.change_grey = use_gain ? (best.a - 1.0) * mean_t : best.a;
  out.change_sigma_grey = std::sqrt(var_r * best.var_a) * (use_gain ? mean_t : 1.0);
  out.ssd_reduction = shift.ssd - best.ssd;
  out.position = best.p;
  out.residual = best.sad;
  const bool inside = best.p.x() >= 0 && best.p.y() >= 0 && best.p.x() <= current.cols - 1 &&
                      best.p.y() <= current.rows - 1;
  out.significant = out.ssd_reduction > out.threshold && inside &&
                    (best.p - lk_position).norm() <= options.brightness_change_max_shift_px;
  return out;
}

bool brightnessChangesAgree(const BrightnessChange& left, const BrightnessChange& right,
                            const TrackingLkOptions& options) {
  if (!left.significant || !right.significant) return false;
  const double sd = std::hypot(left.change_sigma_grey, right.change_sigma_grey);
  return std::abs(left.change_grey - right.change_grey) <= std::sqrt(options.brightness_change_chi2) * sd;
}

}  // namespace pm
