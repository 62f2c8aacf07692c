#include "engine/tracking/lk_brightness_change.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "engine/tracking/bilinear_grid.h"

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

// An image around p on a (2 half + 1 + 2 margin)^2 grid: the window, plus `margin` = 1 pixel for
// central differences where gradients are needed. Every sample has the same sub-pixel fraction,
// so the bilinear weights are shared.
class WindowSampler {
 public:
  WindowSampler(const cv::Mat& image, int half, int margin)
      : c_(image), half_(half), margin_(margin), m_(2 * (half + margin) + 1) {
    s_.resize(size_t(m_ * m_));
  }
  void at(const Vec2& p) {
    const double x = p.x() - half_ - margin_, y = p.y() - half_ - margin_;
    if (sampleBilinearGrid(c_, x, y, m_, s_.data())) return;
    for (int j = 0; j < m_; ++j)  // near the border: clamped
      for (int i = 0; i < m_; ++i) s_[size_t(j * m_ + i)] = sample(c_, x + i, y + j);
  }
  // Window pixel (i, j), 0 <= i, j < 2 half + 1, and its gradient (margin 1 only).
  double v(int i, int j) const { return s_[idx(i, j)]; }
  double gx(int i, int j) const { return 0.5 * (s_[idx(i, j) + 1] - s_[idx(i, j) - 1]); }
  double gy(int i, int j) const { return 0.5 * (s_[idx(i, j) + size_t(m_)] - s_[idx(i, j) - size_t(m_)]); }

 private:
  size_t idx(int i, int j) const { return size_t((j + margin_) * m_ + i + margin_); }
  const cv::Mat& c_;
  int half_, margin_, m_;
  std::vector<double> s_;
};

double model(Photometric m, double a, double t) {
  return m == Photometric::Gain ? a * t : (m == Photometric::Offset ? t + a : t);
}

// The template window T (previous frame at `from`) and the sums its Gauss-Newton normal matrices
// are made of: with the template's gradient standing in for the current window's (as in Bouguet's
// LK) the matrices are fixed for the fit, so each iteration only samples the current window.
struct Template {
  int half = 3, n = 7;
  std::vector<double> t, gx, gy;
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();  // sum grad grad^T
  Eigen::Vector2d sum_g = Eigen::Vector2d::Zero(), sum_gt = Eigen::Vector2d::Zero();  // sum grad, sum grad*T
  double sum_t = 0, sum_tt = 0;
};

Template makeTemplate(const cv::Mat& previous, const Vec2& from, int half) {
  Template tp;
  tp.half = half;
  tp.n = 2 * half + 1;
  WindowSampler w(previous, half, 1);
  w.at(from);
  const size_t nn = size_t(tp.n * tp.n);
  tp.t.resize(nn);
  tp.gx.resize(nn);
  tp.gy.resize(nn);
  for (int j = 0; j < tp.n; ++j)
    for (int i = 0; i < tp.n; ++i) {
      const size_t k = size_t(j * tp.n + i);
      tp.t[k] = w.v(i, j);
      tp.gx[k] = w.gx(i, j);
      tp.gy[k] = w.gy(i, j);
      const Eigen::Vector2d g(tp.gx[k], tp.gy[k]);
      tp.A += g * g.transpose();
      tp.sum_g += g;
      tp.sum_gt += g * tp.t[k];
      tp.sum_t += tp.t[k];
      tp.sum_tt += tp.t[k] * tp.t[k];
    }
  return tp;
}

// The normal matrix of the shift and the photometric parameter a, for the residual
// C(p + x) - model(T): d/dp = a grad T (gain) or grad T, d/da = -T (gain) or -1 (offset).
Eigen::Matrix3d normalMatrix(const Template& tp, Photometric m, double a) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  if (m == Photometric::Gain) {
    H.topLeftCorner<2, 2>() = a * a * tp.A;
    H.block<2, 1>(0, 2) = -a * tp.sum_gt;
    H(2, 2) = tp.sum_tt;
  } else {
    H.topLeftCorner<2, 2>() = tp.A;
    H.block<2, 1>(0, 2) = -tp.sum_g;
    H(2, 2) = double(tp.n * tp.n);
  }
  H.block<1, 2>(2, 0) = H.block<2, 1>(0, 2).transpose();
  return H;
}

// The photometric parameter's optimum at a fixed shift (linear least squares).
double bestA(const WindowSampler& w, const Template& tp, Photometric m) {
  double num = 0;
  for (int j = 0; j < tp.n; ++j)
    for (int i = 0; i < tp.n; ++i) {
      const double c = w.v(i, j), tk = tp.t[size_t(j * tp.n + i)];
      num += m == Photometric::Offset ? c - tk : c * tk;
    }
  if (m == Photometric::Offset) return num / double(tp.n * tp.n);
  return tp.sum_tt > 0 ? num / tp.sum_tt : 1.0;
}

struct Fit {
  Vec2 p;
  double a = 0;        // the offset, or the gain
  double var_a = 0;    // its variance per unit residual variance ([H^-1]_aa)
  double ssd = 0, sad = 0;
  bool ok = false;
};

void scoreWindow(const WindowSampler& w, const Template& tp, Photometric m, double a, Fit& out) {
  out.ssd = out.sad = 0;
  for (int j = 0; j < tp.n; ++j)
    for (int i = 0; i < tp.n; ++i) {
      const double r = w.v(i, j) - model(m, a, tp.t[size_t(j * tp.n + i)]);
      out.ssd += r * r;
      out.sad += std::abs(r);
    }
}

// Gauss-Newton on sum_k (C(p + x_k) - model(T_k))^2 over the shift and the photometric term.
Fit fit(const cv::Mat& current, const Template& tp, Vec2 p, Photometric m, const TrackingLkOptions& o) {
  WindowSampler w(current, tp.half, 0);
  Fit out;
  w.at(p);
  double a = bestA(w, tp, m);
  for (int it = 0; it < o.max_iterations; ++it) {
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int j = 0; j < tp.n; ++j)
      for (int i = 0; i < tp.n; ++i) {
        const size_t k = size_t(j * tp.n + i);
        const double r = w.v(i, j) - model(m, a, tp.t[k]);
        const double s = m == Photometric::Gain ? a : 1.0;
        b += r * Eigen::Vector3d(s * tp.gx[k], s * tp.gy[k], m == Photometric::Gain ? -tp.t[k] : -1.0);
      }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(normalMatrix(tp, m, a));
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().array() > 0).all()) return out;
    const Eigen::Vector3d delta = -ldlt.solve(b);
    if (!delta.allFinite()) return out;
    p += delta.head<2>();
    a += delta.z();
    w.at(p);
    if (delta.head<2>().norm() < o.epsilon_px) break;
  }
  a = bestA(w, tp, m);  // exact at the final shift
  const Eigen::Matrix3d H = normalMatrix(tp, m, a);
  out.var_a = H.inverse()(2, 2);
  if (!std::isfinite(out.var_a) || out.var_a <= 0) return out;
  scoreWindow(w, tp, m, a, out);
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
  const Template tp = makeTemplate(previous, from, half);
  const double mean_t = tp.sum_t / double(n * n);
  // Shift only: LK's own result (it minimizes that SSD); its SSD under this sampling.
  Fit shift;
  {
    WindowSampler w(current, half, 0);
    w.at(lk_position);
    scoreWindow(w, tp, Photometric::None, 0.0, shift);
    shift.ok = true;
  }
  const Fit offset = fit(current, tp, lk_position, Photometric::Offset, options);
  const Fit gain = fit(current, tp, lk_position, Photometric::Gain, options);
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
