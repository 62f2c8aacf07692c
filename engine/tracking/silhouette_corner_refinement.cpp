#include "engine/tracking/silhouette_corner_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "engine/tracking/normal_table.h"

namespace pm {
namespace {

constexpr int kParams = 8;  // vx, vy (from start), a1, a2 (edge normal angles), s, p0, p1, p2
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;

struct Pixel {
  double dx, dy;  // from the start point
  double i, b;    // image and background grey
};

// Standard normal CDF by std::erfc: builds the seed grid's table below (the fit uses normal_table.h).
double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// The wedge of one parameter vector: the edges' normals and the blur's inverse once per vector,
// not per pixel; Phi from the table (normal_table.h: |error| < 1e-9, ~1e-7 grey levels).
struct Wedge {
  const NormalTable& table = NormalTable::instance();
  double vx, vy, c1, s1, c2, s2, inv_blur;
  explicit Wedge(const Params& q)
      : vx(q[0]), vy(q[1]), c1(std::cos(q[2])), s1(std::sin(q[2])), c2(std::cos(q[3])), s2(std::sin(q[3])),
        inv_blur(1.0 / q[4]) {}
  // Distances to the two edges in blur units.
  double z1(double ex, double ey) const { return (c1 * ex + s1 * ey) * inv_blur; }
  double z2(double ex, double ey) const { return (c2 * ex + s2 * ey) * inv_blur; }
  double at(double dx, double dy) const {
    const double ex = dx - vx, ey = dy - vy;
    return table.cdf(z1(ex, ey)) * table.cdf(z2(ex, ey));
  }
};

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
// Levenberg-Marquardt passes use the cubic table of normal_table.h. Taken once per grid (not a
// function-local static tested at every call), and without branches: beyond the table's ends z
// is clamped to them, where phi is within 6.2e-16 of 0 and 1.
class SeedPhi {
 public:
  static const SeedPhi& instance() {
    static const SeedPhi table;
    return table;
  }
  double operator()(double z) const {
    const double x = std::clamp((z + kRange) * kPerUnit, 0.0, double(kSize - 1));
    const int k = std::min(static_cast<int>(x), kSize - 2);
    const double f = x - k;
    return t_[size_t(k)] + f * (t_[size_t(k) + 1] - t_[size_t(k)]);
  }

 private:
  static constexpr double kRange = 8.0;  // phi(-8) < 1e-15
  static constexpr int kPerUnit = 256;
  static constexpr int kSize = static_cast<int>(2 * kRange * kPerUnit) + 1;
  SeedPhi() {
    for (int k = 0; k < kSize; ++k) t_[size_t(k)] = phi(-kRange + double(k) / kPerUnit);
  }
  std::array<double, kSize> t_;
};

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
  const SeedPhi& phiSeed = SeedPhi::instance();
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
  // Every pixel's residual and Jacobian row at `p` (the Jacobian of a trial step comes with its
  // cost: most steps are accepted, and the model's Phi and phi are then looked up once, not for
  // the cost and again for the Jacobian); returns the cost. normalEquations() then forms J^T J and
  // J^T e as two matrix products (a rank-one update per pixel was ~10 % of a fit).
  Eigen::Matrix<double, Eigen::Dynamic, kParams> jac(static_cast<Eigen::Index>(px.size()), kParams);
  Eigen::VectorXd res(static_cast<Eigen::Index>(px.size()));
  auto linearize = [&](const Params& p) {
    // The model's derivatives in closed form (d model / d param; they were forward differences,
    // 9 model evaluations per pixel, most of a fit's cost).
    const Wedge wedge(p);
    const double c1 = wedge.c1, s1 = wedge.s1, c2 = wedge.c2, s2 = wedge.s2, inv_blur = wedge.inv_blur;
    for (size_t k = 0; k < px.size(); ++k) {
      const Pixel& v = px[k];
      const double ex = v.dx - p[0], ey = v.dy - p[1];
      const double z1 = wedge.z1(ex, ey), z2 = wedge.z2(ex, ey);
      const NormalCdfPdf n1 = wedge.table.cdfPdf(z1), n2 = wedge.table.cdfPdf(z2);
      const double f1 = n1.cdf, f2 = n2.cdf, g1 = n1.pdf, g2 = n2.pdf;
      const double w = f1 * f2;
      const double panel = p[5] + p[6] * v.dx + p[7] * v.dy;
      const double k1 = (panel - v.b) * g1 * f2 * inv_blur, k2 = (panel - v.b) * f1 * g2 * inv_blur;  // d model / d (z * s)
      const auto row = static_cast<Eigen::Index>(k);
      res[row] = v.i - (v.b + w * (panel - v.b));
      jac(row, 0) = -(k1 * c1 + k2 * c2);
      jac(row, 1) = -(k1 * s1 + k2 * s2);
      jac(row, 2) = k1 * (-s1 * ex + c1 * ey);
      jac(row, 3) = k2 * (-s2 * ex + c2 * ey);
      jac(row, 4) = -(k1 * z1 + k2 * z2);
      jac(row, 5) = w;
      jac(row, 6) = w * v.dx;
      jac(row, 7) = w * v.dy;
    }
    return res.squaredNorm();
  };
  auto normalEquations = [&](Normal& n, Params& g) {
    n.noalias() = jac.transpose() * jac;
    g.noalias() = jac.transpose() * res;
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
  double c = linearize(q);
  normalEquations(n, g);
  double lambda = 1e-3;
  for (int it = 0; it < o.max_iterations; ++it) {
    Normal a = n;
    a.diagonal() += lambda * n.diagonal().cwiseMax(1e-9);
    const Params step = a.ldlt().solve(g);
    if (!step.allFinite()) break;
    Params t = q + step;
    t[4] = std::clamp(t[4], o.min_blur_px, o.max_blur_px);
    const double ct = linearize(t);
    if (ct < c) {
      const bool small = step.head<2>().norm() < 1e-4;
      q = t;
      c = ct;
      normalEquations(n, g);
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
  const Wedge wedge(q);
  for (const auto& v : near) {
    const double w = wedge.at(v.dx, v.dy);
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
