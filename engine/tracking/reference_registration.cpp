#include "engine/tracking/reference_registration.h"

#include <cmath>

#include <Eigen/Dense>

#include "engine/tracking/bilinear_grid.h"

namespace pm {
namespace {

// Bilinear grey value at (x, y); false outside the image (with a one-pixel margin).
bool sample(const cv::Mat& img, double x, double y, double& v) {
  if (!(x >= 0.0 && y >= 0.0 && x < img.cols - 1.0 && y < img.rows - 1.0)) return false;
  const int x0 = int(x), y0 = int(y);
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0) + x0;
  const uchar* r1 = img.ptr<uchar>(y0 + 1) + x0;
  v = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return true;
}

double zncc(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = double(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : -1.0;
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
                                   const ReferenceRegistrationOptions& o) {
  ReferenceMatch out;
  out.position = start;
  if (reference.empty() || current.empty() || reference.type() != CV_8UC1 || current.type() != CV_8UC1 ||
      !reference_mf.allFinite() || !start.allFinite() || std::abs(A.determinant()) < 1e-6)
    return out;
  const int h = o.window_px / 2, w = 2 * h + 1, m = w * w, pw = w + 2;
  const Eigen::Matrix2d Ai = A.inverse();
  // The reference window, warped into the current frame's geometry: T(x) = R(r + A^-1 x).
  std::vector<double> T(static_cast<size_t>(m)), P(static_cast<size_t>(pw * pw));
  for (int y = -h, k = 0; y <= h; ++y)
    for (int x = -h; x <= h; ++x, ++k) {
      const Vec2 p = reference_mf + Ai * Vec2(x, y);
      if (!sample(reference, p.x(), p.y(), T[size_t(k)])) return out;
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
    // (gain dI/dx, gain dI/dy, I, 1). The sums are named scalars, not arrays indexed in a loop:
    // GCC's vectorization of the array form went through the stack and stalled on every pixel
    // (store-to-load forwarding; 40 % of this function's time). Same sums in the same order.
    const double half_gain = gain * 0.5;
    double h00 = 0, h01 = 0, h02 = 0, h03 = 0, h11 = 0, h12 = 0, h13 = 0, h22 = 0, h23 = 0, h33 = 0;
    double g0 = 0, g1 = 0, g2 = 0, g3 = 0;
    for (int y = -h, k = 0; y <= h; ++y) {
      const double* row = &P[size_t((y + h + 1) * pw + 1)];  // row[x + h] = at(x, y)
      for (int x = -h; x <= h; ++x, ++k) {
        const double* p = row + (x + h);
        const double v = *p;
        const double jx = half_gain * (p[1] - p[-1]), jy = half_gain * (p[pw] - p[-pw]);
        const double e = gain * v + offset - T[size_t(k)];
        g0 += jx * e, g1 += jy * e, g2 += v * e, g3 += e;
        h00 += jx * jx, h01 += jx * jy, h02 += jx * v, h03 += jx;
        h11 += jy * jy, h12 += jy * v, h13 += jy;
        h22 += v * v, h23 += v;
        h33 += 1.0;
      }
    }
    Eigen::Matrix4d Hm;
    Hm << h00, h01, h02, h03, h01, h11, h12, h13, h02, h12, h22, h23, h03, h13, h23, h33;
    const Eigen::Vector4d step = Hm.ldlt().solve(-Eigen::Vector4d(g0, g1, g2, g3));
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
  out.zncc = zncc(T, I);
  out.shift_px = (c - start).norm();
  out.accepted = converged && out.zncc >= o.min_zncc && out.shift_px <= o.max_shift_px;
  return out;
}

}  // namespace pm
