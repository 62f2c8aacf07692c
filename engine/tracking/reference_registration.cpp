#include "engine/tracking/reference_registration.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "engine/tracking/bilinear_grid.h"

namespace pm {
namespace {

// Variance factor of a bilinear sample at sub-pixel fractions (fx, fy): the weights' squares.
double bilinearVarianceFactor(double fx, double fy) {
  return ((1 - fx) * (1 - fx) + fx * fx) * ((1 - fy) * (1 - fy) + fy * fy);
}

// Bilinear grey value at (x, y); false outside the image (with a one-pixel margin). Adds the
// sample's noise variance factor to *variance_factor when given.
bool sample(const cv::Mat& img, double x, double y, double& v, double* variance_factor = nullptr) {
  if (!(x >= 0.0 && y >= 0.0 && x < img.cols - 1.0 && y < img.rows - 1.0)) return false;
  const int x0 = int(x), y0 = int(y);
  const double fx = x - x0, fy = y - y0;
  if (variance_factor) *variance_factor += bilinearVarianceFactor(fx, fy);
  const uchar* r0 = img.ptr<uchar>(y0) + x0;
  const uchar* r1 = img.ptr<uchar>(y0 + 1) + x0;
  v = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return true;
}

// ZNCC of `a` and `b`; with noise variances var_a / var_b (grey^2 per sample) the correlation of
// the underlying signals (Spearman's correction for attenuation: noise independent of the signal
// and between the windows adds to each window's variance, not to their covariance). -1 when a
// window holds no variance beyond its noise.
double zncc(const std::vector<double>& a, const std::vector<double>& b, double var_a = 0.0, double var_b = 0.0) {
  const double n = double(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  // The sums of squared deviations from the window's mean hold (n - 1) noise variances.
  saa -= (n - 1.0) * var_a, sbb -= (n - 1.0) * var_b;
  if (!(saa > 0 && sbb > 0)) return -1.0;
  return std::min(1.0, sab / std::sqrt(saa * sbb));
}

}  // namespace

double referenceFusionGain(double step_sigma, double match_sigma) {
  const double q = step_sigma * step_sigma, r = match_sigma * match_sigma;
  if (r <= 0.0) return 1.0;
  if (q <= 0.0) return 0.0;
  const double p = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
  return p / (p + r);
}

Eigen::Matrix2d patternAffine(const std::vector<Vec2>& from, const std::vector<Vec2>& to) {
  std::vector<size_t> k;
  for (size_t i = 0; i < from.size() && i < to.size(); ++i)
    if (from[i].allFinite() && to[i].allFinite()) k.push_back(i);
  if (k.size() < 3) return Eigen::Matrix2d::Identity();
  Vec2 mf = Vec2::Zero(), mt = Vec2::Zero();
  for (size_t i : k) mf += from[i], mt += to[i];
  mf /= double(k.size()), mt /= double(k.size());
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero(), C = Eigen::Matrix2d::Zero();
  for (size_t i : k) {
    const Vec2 a = from[i] - mf, b = to[i] - mt;
    S += a * a.transpose();
    C += b * a.transpose();
  }
  if (std::abs(S.determinant()) < 1e-9 * S.squaredNorm()) return Eigen::Matrix2d::Identity();
  return C * S.inverse();
}

ReferenceMatch registerToReference(const cv::Mat& reference, const Vec2& reference_mf, const cv::Mat& current,
                                   const Vec2& start, const Eigen::Matrix2d& A,
                                   const ReferenceRegistrationOptions& o, double excess_noise_variance) {
  ReferenceMatch out;
  out.position = start;
  if (reference.empty() || current.empty() || reference.type() != CV_8UC1 || current.type() != CV_8UC1 ||
      !reference_mf.allFinite() || !start.allFinite() || std::abs(A.determinant()) < 1e-6)
    return out;
  const int h = o.window_px / 2, w = 2 * h + 1, m = w * w, pw = w + 2;
  const Eigen::Matrix2d Ai = A.inverse();
  // The reference window, warped into the current frame's geometry: T(x) = R(r + A^-1 x).
  std::vector<double> T(static_cast<size_t>(m)), P(static_cast<size_t>(pw * pw));
  double t_variance_factor = 0.0;  // summed over the window (the excess noise's share in T)
  for (int y = -h, k = 0; y <= h; ++y)
    for (int x = -h; x <= h; ++x, ++k) {
      const Vec2 p = reference_mf + Ai * Vec2(x, y);
      if (!sample(reference, p.x(), p.y(), T[size_t(k)], &t_variance_factor)) return out;
    }
  // The current window with a one-pixel rim (for central differences) at `c`: every pixel has
  // the same sub-pixel fraction, so the bilinear weights are shared.
  auto window = [&](const Vec2& c) {
    return sampleBilinearGrid(current, c.x() - (h + 1), c.y() - (h + 1), pw, P.data());
  };
  auto at = [&](int x, int y) { return P[size_t((y + h + 1) * pw + x + h + 1)]; };
  Vec2 c = start;
  if (!window(c)) return out;
  double gain = 1.0, offset = 0.0;
  {  // start with the offset that matches the window means
    double sum_i = 0.0, sum_t = 0.0;
    for (int y = -h, k = 0; y <= h; ++y)
      for (int x = -h; x <= h; ++x, ++k) sum_i += at(x, y), sum_t += T[size_t(k)];
    offset = (sum_t - sum_i) / m;
  }
  bool converged = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    // Gauss-Newton on (dx, dy, gain, offset): e = gain I(c + x) + offset - T(x), Jacobian
    // (gain dI/dx, gain dI/dy, I, 1). The 14 sums are named, two to a 128-bit register (each
    // lane is one sum, added pixel by pixel in the same order as a scalar loop would): GCC's own
    // vectorization of the array form went through the stack and stalled on every pixel.
    typedef double Pair __attribute__((vector_size(16)));
    const double half_gain = gain * 0.5;
    const Pair hg = {half_gain, half_gain};
    Pair g01 = {0, 0}, g23 = {0, 0};        // g0 g1 | g2 g3
    Pair h00_01 = {0, 0}, h11_12 = {0, 0};  // H00 H01 | H11 H12
    Pair h02_22 = {0, 0}, h03_13 = {0, 0};  // H02 H22 | H03 H13
    Pair h23_33 = {0, 0};                   // H23 H33
    for (int y = -h, k = 0; y <= h; ++y) {
      const double* row = &P[size_t((y + h + 1) * pw + 1)];  // row[x + h] = at(x, y)
      for (int x = -h; x <= h; ++x, ++k) {
        const double* p = row + (x + h);
        const double v = *p;
        const Pair fwd = {p[1], p[pw]}, back = {p[-1], p[-pw]};
        const Pair j = hg * (fwd - back);  // (jx, jy)
        const double e = gain * v + offset - T[size_t(k)];
        const Pair ee = {e, e}, v1 = {v, 1.0}, vv = {v, v};
        g01 += j * ee;
        g23 += v1 * ee;
        const Pair jx = {j[0], j[0]}, jy_v = {j[1], v}, jx_v = {j[0], v}, jyy = {j[1], j[1]};
        h00_01 += jx * j;
        h11_12 += jyy * jy_v;
        h02_22 += jx_v * vv;
        h03_13 += j;
        h23_33 += v1;
      }
    }
    Eigen::Matrix4d Hm;
    Hm << h00_01[0], h00_01[1], h02_22[0], h03_13[0],  //
        h00_01[1], h11_12[0], h11_12[1], h03_13[1],    //
        h02_22[0], h11_12[1], h02_22[1], h23_33[0],    //
        h03_13[0], h03_13[1], h23_33[0], h23_33[1];
    Eigen::Vector4d grad(g01[0], g01[1], g23[0], g23[1]);
    if (o.gain_noise_correction && excess_noise_variance > 0.0) {
      // ReferenceRegistrationOptions::gain_noise_correction: the current window's excess noise
      // (its share after the bilinear sampling at c) removed from the gain's sums.
      const double gx = c.x() - (h + 1), gy = c.y() - (h + 1);
      const double noise = m * excess_noise_variance * bilinearVarianceFactor(gx - std::floor(gx), gy - std::floor(gy));
      Hm(2, 2) -= noise;
      grad[2] -= gain * noise;
    }
    const Eigen::Vector4d step = Hm.ldlt().solve(-grad);
    if (!step.allFinite()) return out;
    c += step.head<2>();
    gain += step[2];
    offset += step[3];
    if ((c - start).norm() > o.max_shift_px + 1.0 || !(gain > 0.2)) return out;  // diverging
    if (!window(c)) return out;
    if (step.head<2>().norm() < o.epsilon_px) {
      converged = true;
      break;
    }
  }
  std::vector<double> I(static_cast<size_t>(m));
  for (int y = -h, k = 0; y <= h; ++y)
    for (int x = -h; x <= h; ++x, ++k) I[size_t(k)] = at(x, y);
  out.position = c;
  if (excess_noise_variance > 0.0) {
    // Bilinear interpolation averages the noise: T's factor per sample, I's shared by the window.
    const double gx = c.x() - (h + 1), gy = c.y() - (h + 1);
    const double i_factor = bilinearVarianceFactor(gx - std::floor(gx), gy - std::floor(gy));
    out.zncc = zncc(T, I, excess_noise_variance * t_variance_factor / m, excess_noise_variance * i_factor);
  } else {
    out.zncc = zncc(T, I);
  }
  out.shift_px = (c - start).norm();
  out.accepted = converged && out.zncc >= o.min_zncc && out.shift_px <= o.max_shift_px;
  return out;
}

}  // namespace pm
