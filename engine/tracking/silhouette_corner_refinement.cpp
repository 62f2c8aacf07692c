#include "engine/tracking/silhouette_corner_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

namespace pm {
namespace {

constexpr int kParams = 8;  // vx, vy (from start), a1, a2 (edge normal angles), s, p0, p1, p2
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;

struct Pixel {
  double dx, dy;  // from the start point
  double i, b;    // image and background grey
};

double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }  // standard normal CDF

double wedge(const Params& q, double dx, double dy) {
  const double ex = dx - q[0], ey = dy - q[1];
  const double d1 = std::cos(q[2]) * ex + std::sin(q[2]) * ey;
  const double d2 = std::cos(q[3]) * ex + std::sin(q[3]) * ey;
  return phi(d1 / q[4]) * phi(d2 / q[4]);
}

double residual(const Params& q, const Pixel& p) {
  const double w = wedge(q, p.dx, p.dy);
  const double panel = q[5] + q[6] * p.dx + q[7] * p.dy;
  return p.i - (p.b + w * (panel - p.b));
}

std::vector<Pixel> disk(const cv::Mat& grey, const cv::Mat& bg, const Vec2& start, const Vec2& centre, double radius,
                        bool* inside) {
  std::vector<Pixel> out;
  const int x0 = static_cast<int>(std::floor(centre.x() - radius)), x1 = static_cast<int>(std::ceil(centre.x() + radius));
  const int y0 = static_cast<int>(std::floor(centre.y() - radius)), y1 = static_cast<int>(std::ceil(centre.y() + radius));
  *inside = x0 >= 0 && y0 >= 0 && x1 < grey.cols && y1 < grey.rows;
  if (!*inside) return out;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if ((Vec2(x, y) - centre).squaredNorm() <= radius * radius)
        out.push_back({x - start.x(), y - start.y(), double(grey.at<uchar>(y, x)), double(bg.at<uchar>(y, x))});
  return out;
}

// phi from a table, linearly interpolated (error < 1e-6): the seed grid evaluates it ~450k
// times per fit, which with erfc was ~10 ms of a ~14 ms fit; the seed only starts the fit, whose
// Levenberg-Marquardt passes use phi itself.
double phiSeed(double z) {
  constexpr double kRange = 8.0;   // phi(-8) < 1e-15
  constexpr int kPerUnit = 256;
  constexpr int kSize = static_cast<int>(2 * kRange * kPerUnit) + 1;
  static const std::vector<double> table = [] {
    std::vector<double> t(kSize);
    for (int k = 0; k < kSize; ++k) t[size_t(k)] = phi(-kRange + double(k) / kPerUnit);
    return t;
  }();
  const double x = (z + kRange) * kPerUnit;
  if (!(x > 0.0)) return 0.0;
  if (x >= kSize - 1) return 1.0;
  const int k = static_cast<int>(x);
  const double f = x - k;
  return table[size_t(k)] + f * (table[size_t(k) + 1] - table[size_t(k)]);
}

// Best wedge on the seed grid (blur 1 px, constant panel grey in closed form).
// `guide`: only its two normals are tried.
Params seedGrid(const std::vector<Pixel>& px, double half, const SilhouetteCornerOptions& o,
                const SilhouetteCornerResult* guide) {
  const int nd = guide ? 2 : std::max(4, o.seed_directions);
  auto angle = [&](int k) { return guide ? guide->normal_rad[k] : 2 * M_PI * k / nd; };
  const int steps = std::max(0, static_cast<int>(std::floor(half / o.seed_step_px)));
  const double min_sep = o.min_angle_deg * M_PI / 180.0;
  Params best = Params::Zero();
  double best_cost = std::numeric_limits<double>::max();
  std::vector<std::vector<double>> ph(static_cast<size_t>(nd), std::vector<double>(px.size()));
  for (int iy = -steps; iy <= steps; ++iy)
    for (int ix = -steps; ix <= steps; ++ix) {
      const double vx = ix * o.seed_step_px, vy = iy * o.seed_step_px;
      for (int k = 0; k < nd; ++k) {
        const double a = angle(k), c = std::cos(a), s = std::sin(a);
        for (size_t n = 0; n < px.size(); ++n) ph[k][n] = phiSeed(c * (px[n].dx - vx) + s * (px[n].dy - vy));
      }
      for (int k1 = 0; k1 < nd; ++k1)
        for (int k2 = k1 + 1; k2 < nd; ++k2) {
          // Interior angle pi - angle(n1, n2) within [min, pi - min].
          const double normals = std::acos(std::clamp(std::cos(angle(k2) - angle(k1)), -1.0, 1.0));
          if (!guide && (normals < min_sep || normals > M_PI - min_sep)) continue;
          double syy = 0, swy = 0, sww = 0;
          for (size_t n = 0; n < px.size(); ++n) {
            const double w = ph[k1][n] * ph[k2][n];
            const double y = px[n].i - px[n].b + w * px[n].b;
            syy += y * y;
            swy += w * y;
            sww += w * w;
          }
          const double cost = sww > 1e-9 ? syy - swy * swy / sww : syy;
          if (cost < best_cost) {
            best_cost = cost;
            best << vx, vy, angle(k1), angle(k2), guide ? guide->blur_px : 1.0, sww > 1e-9 ? swy / sww : 0.0, 0, 0;
          }
        }
    }
  return best;
}

struct Fit {
  Params q;
  Normal normal;
  double rms = 0.0;
  bool ok = false;
};

// `guided`: the edge normals and the blur stay as given.
Fit levenbergMarquardt(const std::vector<Pixel>& px, Params q, const SilhouetteCornerOptions& o, bool guided) {
  auto cost = [&](const Params& p) {
    double c = 0;
    for (const auto& v : px) {
      const double e = residual(p, v);
      c += e * e;
    }
    return c;
  };
  auto linearize = [&](const Params& p, Normal& n, Params& g) {
    n.setZero();
    g.setZero();
    // The model's derivatives in closed form (d model / d param; they were forward differences,
    // 9 model evaluations per pixel, most of a fit's cost).
    const double c1 = std::cos(p[2]), s1 = std::sin(p[2]), c2 = std::cos(p[3]), s2 = std::sin(p[3]), blur = p[4];
    const double inv_sqrt_2pi = 1.0 / std::sqrt(2.0 * M_PI);
    Eigen::Matrix<double, kParams, 1> j;
    for (const auto& v : px) {
      const double ex = v.dx - p[0], ey = v.dy - p[1];
      const double z1 = (c1 * ex + s1 * ey) / blur, z2 = (c2 * ex + s2 * ey) / blur;
      const double f1 = phi(z1), f2 = phi(z2);
      const double g1 = std::exp(-0.5 * z1 * z1) * inv_sqrt_2pi, g2 = std::exp(-0.5 * z2 * z2) * inv_sqrt_2pi;
      const double w = f1 * f2;
      const double panel = p[5] + p[6] * v.dx + p[7] * v.dy;
      const double e = v.i - (v.b + w * (panel - v.b));
      const double k1 = (panel - v.b) * g1 * f2 / blur, k2 = (panel - v.b) * f1 * g2 / blur;  // d model / d (z * s)
      j[0] = -(k1 * c1 + k2 * c2);
      j[1] = -(k1 * s1 + k2 * s2);
      j[2] = k1 * (-s1 * ex + c1 * ey);
      j[3] = k2 * (-s2 * ex + c2 * ey);
      j[4] = -(k1 * z1 + k2 * z2);
      j[5] = w;
      j[6] = w * v.dx;
      j[7] = w * v.dy;
      n.selfadjointView<Eigen::Lower>().rankUpdate(j);
      g += j * e;
    }
    n.triangularView<Eigen::StrictlyUpper>() = n.transpose();
    // Fixed parameters: identity rows, no gradient.
    auto fix = [&](int k) { n.row(k).setZero(); n.col(k).setZero(); n(k, k) = 1.0; g[k] = 0.0; };
    if (guided) {
      fix(2);
      fix(3);
      fix(4);
    }
  };
  Fit fit;
  Normal n;
  Params g;
  double c = cost(q);
  linearize(q, n, g);
  double lambda = 1e-3;
  for (int it = 0; it < o.max_iterations; ++it) {
    Normal a = n;
    a.diagonal() += lambda * n.diagonal().cwiseMax(1e-9);
    const Params step = a.ldlt().solve(g);
    if (!step.allFinite()) break;
    Params t = q + step;
    t[4] = std::clamp(t[4], o.min_blur_px, o.max_blur_px);
    const double ct = cost(t);
    if (ct < c) {
      const bool small = step.head<2>().norm() < 1e-4;
      q = t;
      c = ct;
      linearize(q, n, g);
      lambda = std::max(lambda / 10.0, 1e-9);
      if (small) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  fit.q = q;
  fit.normal = n;
  fit.rms = std::sqrt(c / std::max<double>(1.0, static_cast<double>(px.size()) - kParams));
  fit.ok = q.allFinite();
  return fit;
}

}  // namespace

const char* silhouetteCornerStatusName(SilhouetteCornerStatus s) {
  switch (s) {
    case SilhouetteCornerStatus::Refined: return "refined";
    case SilhouetteCornerStatus::Disabled: return "disabled";
    case SilhouetteCornerStatus::OutsideImage: return "outside_image";
    case SilhouetteCornerStatus::NoFit: return "no_fit";
    case SilhouetteCornerStatus::LowContrast: return "low_contrast";
    case SilhouetteCornerStatus::Residual: return "residual";
    case SilhouetteCornerStatus::Imprecise: return "imprecise";
  }
  return "unknown";
}

SilhouetteCornerResult refineSilhouetteCorner(const cv::Mat& grey, const cv::Mat& bg, const Vec2& start, double half,
                                              double noise_sigma, const SilhouetteCornerOptions& o,
                                              bool start_is_corner, const SilhouetteCornerResult* guide,
                                              bool guide_fixes_edges) {
  SilhouetteCornerResult out{start};
  if (!o.enabled) return out;
  out.status = SilhouetteCornerStatus::OutsideImage;
  if (grey.type() != CV_8UC1 || bg.type() != CV_8UC1 || grey.size() != bg.size() || !start.allFinite() ||
      noise_sigma <= 0)
    return out;
  bool inside = false;
  const std::vector<Pixel> wide = disk(grey, bg, start, start, half + o.arm_px, &inside);
  if (!inside) return out;
  out.status = SilhouetteCornerStatus::NoFit;
  if (guide && guide->status != SilhouetteCornerStatus::Refined) guide = nullptr;
  const bool fixed = guide != nullptr && guide_fixes_edges;
  Fit fit = levenbergMarquardt(wide, seedGrid(wide, half, o, guide), o, fixed);
  if (!fit.ok) return out;
  // Second pass on the arms' disk around the fitted vertex.
  const std::vector<Pixel> near = disk(grey, bg, start, start + fit.q.head<2>(), o.arm_px, &inside);
  if (!inside) return out;
  fit = levenbergMarquardt(near, fit.q, o, fixed);
  if (!fit.ok) return out;
  const Params& q = fit.q;
  out.normal_rad[0] = q[2];
  out.normal_rad[1] = q[3];
  out.blur_px = q[4];
  const double normals = std::acos(std::clamp(std::cos(q[2] - q[3]), -1.0, 1.0));
  out.angle_deg = 180.0 - normals * 180.0 / M_PI;
  if (std::abs(q[0]) > half || std::abs(q[1]) > half || out.angle_deg < o.min_angle_deg ||
      out.angle_deg > 180.0 - o.min_angle_deg)
    return out;
  double contrast = 0;
  int edge = 0;
  for (const auto& v : near) {
    const double w = wedge(q, v.dx, v.dy);
    if (w <= 0.2 || w >= 0.8) continue;
    contrast += std::abs(q[5] + q[6] * v.dx + q[7] * v.dy - v.b);
    ++edge;
  }
  if (edge == 0) return out;
  out.contrast_sigma = contrast / edge / noise_sigma;
  out.residual_sigma = fit.rms / noise_sigma;
  if (out.contrast_sigma < o.min_contrast_sigma) {
    out.status = SilhouetteCornerStatus::LowContrast;
    return out;
  }
  if (out.residual_sigma > o.max_residual_sigma) {
    out.status = SilhouetteCornerStatus::Residual;
    return out;
  }
  // Covariance with the residual's own scale (both frames' noise and any model misfit), at least
  // one frame's noise.
  const double scale = std::max(fit.rms, noise_sigma);
  const Normal cov = fit.normal.ldlt().solve(Normal::Identity()) * (scale * scale);
  out.vertex_std_px = std::sqrt(std::max(cov(0, 0), cov(1, 1)));
  if (!std::isfinite(out.vertex_std_px) || out.vertex_std_px > (start_is_corner ? o.max_vertex_std_px : o.max_vertex_std_click_px)) {
    out.status = SilhouetteCornerStatus::Imprecise;
    return out;
  }
  out.vertex = start + q.head<2>();
  out.status = SilhouetteCornerStatus::Refined;
  return out;
}

}  // namespace pm
