#include "engine/tracking/hole_centre_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace pm {
namespace {

constexpr int kParams = 8;  // cx, cy, r, s, a, b0, bx, by (patch coordinates)
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;

struct Seed {
  Vec2 centre;
  double radius = 0.0;
  bool found = false;
};

// Strongest scale-normalized LoG extremum (either polarity) within the window around `start`.
Seed logSeed(const cv::Mat& grey, const Vec2& start, double half, const HoleCentreOptions& o) {
  Seed seed;
  const int pad = static_cast<int>(std::ceil(half + 3.0 * o.log_sigma_max_px)) + 1;
  const int sx = static_cast<int>(std::lround(start.x())), sy = static_cast<int>(std::lround(start.y()));
  const cv::Rect want(sx - pad, sy - pad, 2 * pad + 1, 2 * pad + 1);
  const cv::Rect rect = want & cv::Rect(0, 0, grey.cols, grey.rows);
  if (rect.width < 3 || rect.height < 3) return seed;
  cv::Mat f;
  grey(rect).convertTo(f, CV_32F);
  const int steps = std::max(1, o.log_scales);
  double best = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double sigma = steps == 1 ? o.log_sigma_min_px
                                    : o.log_sigma_min_px * std::pow(o.log_sigma_max_px / o.log_sigma_min_px,
                                                                    static_cast<double>(k) / (steps - 1));
    cv::Mat g, lap;
    cv::GaussianBlur(f, g, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
    cv::Laplacian(g, lap, CV_32F, 1, 1.0, 0.0, cv::BORDER_REFLECT);
    for (int y = 0; y < rect.height; ++y)
      for (int x = 0; x < rect.width; ++x) {
        const double px = x + rect.x, py = y + rect.y;
        if (std::abs(px - start.x()) > half || std::abs(py - start.y()) > half) continue;
        const double v = std::abs(lap.at<float>(y, x)) * sigma * sigma;
        if (v > best) {
          best = v;
          seed = {Vec2(px, py), sigma * std::sqrt(2.0), true};
        }
      }
  }
  return seed;
}

// Blurred disk on a planar background at pixel offset (dx, dy) from the patch origin, and its
// derivatives with respect to the parameters.
double model(const Params& p, double dx, double dy, Eigen::Matrix<double, kParams, 1>* jac) {
  const double ex = dx - p[0], ey = dy - p[1];
  const double rho = std::sqrt(ex * ex + ey * ey + 1e-12);
  const double s = p[3];
  const double z = (rho - p[2]) / s;
  const double disk = 0.5 * std::erfc(z / std::sqrt(2.0));
  const double phi = std::exp(-0.5 * z * z) / (std::sqrt(2.0 * M_PI) * s);  // -d disk / d rho
  if (jac) {
    const double a = p[4];
    (*jac)[0] = a * phi * ex / rho;
    (*jac)[1] = a * phi * ey / rho;
    (*jac)[2] = a * phi;
    (*jac)[3] = a * phi * z;
    (*jac)[4] = disk;
    (*jac)[5] = 1.0;
    (*jac)[6] = dx;
    (*jac)[7] = dy;
  }
  return p[5] + p[6] * dx + p[7] * dy + p[4] * disk;
}

struct Fit {
  Params p;
  Normal normal;       // J^T J at the solution
  double rms = 0.0;    // residual RMS
  int pixels = 0;
  bool ok = false;
  bool stalled = false;  // stopped early: stalled above the caller's rejection bound
};

// Early rejection of a fit that cannot pass the caller's residual bound. A corner or an edge fitted
// by a disk does not converge to a small step: it stalls and crawls for the remaining iterations
// at a nearly constant residual. Once an accepted step lowers the cost by less than
// kStallDecrease (relative) while the RMS is above kStallMargin x the bound, the fit is given
// up: the caller rejects it on the residual, as it would after the remaining iterations (after a
// second pass it is then reported as Residual where the full fit may have ended as NoFit; only
// Refined changes an MF). Measured on every fit of 16 simulator set-ups (seeds 1-2 x 8 scenarios)
// and 2 SLS links: 548 fits, 12 of them refined holes, which end at 0.9-1.2 sigma_n (bound 1.4);
// none of the fits that stalled so ended within its bound, about a quarter of the LM evaluations
// are skipped, and every set-up and link result is bit-identical (also on seed 3).
constexpr double kStallDecrease = 1e-3;
constexpr double kStallMargin = 1.2;

// Levenberg-Marquardt fit on the square patch of half size `h` around integer pixel (ox, oy).
// `reject_rms` > 0: the caller's rejection bound on the residual RMS (early rejection above).
// The normal matrix J^T J is accumulated on its upper triangle and mirrored: the same products
// and sums as the full outer product (bit-identical), with 36 of its 64 multiply-adds per pixel.
Fit fitDisk(const cv::Mat& grey, int ox, int oy, int h, Params p, const HoleCentreOptions& o,
            double reject_rms) {
  Fit fit;
  if (ox - h < 0 || oy - h < 0 || ox + h >= grey.cols || oy + h >= grey.rows) return fit;
  std::vector<std::array<double, 3>> px;  // dx, dy, intensity
  px.reserve(static_cast<size_t>((2 * h + 1) * (2 * h + 1)));
  for (int y = -h; y <= h; ++y)
    for (int x = -h; x <= h; ++x) px.push_back({double(x), double(y), double(grey.at<uchar>(oy + y, ox + x))});
  auto evaluate = [&](const Params& q, Normal* n, Params* g) {
    double cost = 0.0;
    if (n) n->setZero();
    if (g) g->setZero();
    Eigen::Matrix<double, kParams, 1> j;
    for (const auto& v : px) {
      const double e = v[2] - model(q, v[0], v[1], n ? &j : nullptr);
      cost += e * e;
      if (n) {
        for (int c = 0; c < kParams; ++c)
          for (int r = 0; r <= c; ++r) (*n)(r, c) += j[r] * j[c];
        *g += j * e;
      }
    }
    if (n)
      for (int c = 0; c < kParams; ++c)
        for (int r = c + 1; r < kParams; ++r) (*n)(r, c) = (*n)(c, r);
    return cost;
  };
  auto clampParams = [&](Params& q) {
    q[2] = std::clamp(q[2], 0.25, 2.0 * o.max_radius_px);
    q[3] = std::clamp(q[3], o.min_blur_px, o.max_blur_px);
  };
  double lambda = 1e-3;
  Normal n;
  Params g;
  double cost = evaluate(p, &n, &g);
  const double dof = std::max(1, static_cast<int>(px.size()) - kParams);
  for (int it = 0; it < o.max_iterations; ++it) {
    Normal a = n;
    a.diagonal() += lambda * n.diagonal().cwiseMax(1e-9);
    const Params step = a.ldlt().solve(g);
    if (!step.allFinite()) break;
    Params q = p + step;
    clampParams(q);
    Normal nq;
    Params gq;
    const double cq = evaluate(q, &nq, &gq);
    if (cq < cost) {
      const bool small = step.head<2>().norm() < 1e-4 && std::abs(step[2]) < 1e-4;
      const bool stalled = reject_rms > 0 && cost - cq < kStallDecrease * cost &&
                           std::sqrt(cq / dof) > kStallMargin * reject_rms;
      p = q;
      n = nq;
      g = gq;
      cost = cq;
      lambda = std::max(lambda / 10.0, 1e-9);
      if (small) break;
      if (stalled) {
        fit.stalled = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  fit.p = p;
  fit.normal = n;
  fit.pixels = static_cast<int>(px.size());
  fit.rms = std::sqrt(cost / dof);
  fit.ok = p.allFinite();
  return fit;
}

int fitHalf(double radius, double blur, const HoleCentreOptions& o) {
  return static_cast<int>(std::ceil(radius + o.margin_blur_widths * blur)) + 1;
}

}  // namespace

const char* holeCentreStatusName(HoleCentreStatus s) {
  switch (s) {
    case HoleCentreStatus::Refined: return "refined";
    case HoleCentreStatus::Disabled: return "disabled";
    case HoleCentreStatus::OutsideImage: return "outside_image";
    case HoleCentreStatus::NoFit: return "no_fit";
    case HoleCentreStatus::LowContrast: return "low_contrast";
    case HoleCentreStatus::Residual: return "residual";
    case HoleCentreStatus::Imprecise: return "imprecise";
  }
  return "unknown";
}

HoleCentreResult refineHoleCentre(const cv::Mat& grey, const Vec2& start, double half, double noise_sigma,
                                  const HoleCentreOptions& o) {
  HoleCentreResult out{start};
  if (!o.enabled) return out;
  out.status = HoleCentreStatus::OutsideImage;
  if (grey.type() != CV_8UC1 || !start.allFinite()) return out;
  const double sigma_n = o.noise_sigma_grey > 0 ? o.noise_sigma_grey : noise_sigma;
  const Seed seed = logSeed(grey, start, half, o);
  if (!seed.found) return out;
  // Seed: the LoG extremum, its radius, a blur of 1 px, background from the patch border.
  Params p;
  const double r0 = std::clamp(seed.radius, o.min_radius_px, o.max_radius_px);
  int ox = static_cast<int>(std::lround(seed.centre.x())), oy = static_cast<int>(std::lround(seed.centre.y()));
  int h = fitHalf(r0, 1.0, o);
  if (ox - h < 0 || oy - h < 0 || ox + h >= grey.cols || oy + h >= grey.rows) return out;
  double border = 0.0;
  int nb = 0;
  for (int k = -h; k <= h; ++k) {
    border += grey.at<uchar>(oy - h, ox + k) + grey.at<uchar>(oy + h, ox + k) + grey.at<uchar>(oy + k, ox - h) +
              grey.at<uchar>(oy + k, ox + h);
    nb += 4;
  }
  border /= nb;
  p << 0, 0, r0, 1.0, double(grey.at<uchar>(oy, ox)) - border, border, 0, 0;
  out.status = HoleCentreStatus::NoFit;
  // A first fit twice the residual bound off is no disk (a corner, an edge): no second pass.
  const double first_bound = 2.0 * o.max_residual_sigma * sigma_n;
  Fit fit = fitDisk(grey, ox, oy, h, p, o, first_bound);
  if (!fit.ok) return out;
  if (sigma_n > 0 && fit.rms > first_bound) {
    out.status = HoleCentreStatus::Residual;
    out.residual_sigma = fit.rms / sigma_n;
    return out;
  }
  // Second pass on a patch re-centred on the disk and sized by its fitted radius and blur.
  {
    const Vec2 c(ox + fit.p[0], oy + fit.p[1]);
    const int nx = static_cast<int>(std::lround(c.x())), ny = static_cast<int>(std::lround(c.y()));
    Params q = fit.p;
    q[0] = c.x() - nx;
    q[1] = c.y() - ny;
    q[5] += fit.p[6] * (nx - ox) + fit.p[7] * (ny - oy);
    const double rr = std::clamp(q[2], o.min_radius_px, o.max_radius_px);
    ox = nx;
    oy = ny;
    h = fitHalf(rr, q[3], o);
    fit = fitDisk(grey, ox, oy, h, q, o, o.max_residual_sigma * sigma_n);
    if (!fit.ok) return out;
    if (fit.stalled) {  // above the residual bound: rejected below in any case
      out.status = HoleCentreStatus::Residual;
      out.residual_sigma = fit.rms / sigma_n;
      return out;
    }
  }
  const Vec2 centre(ox + fit.p[0], oy + fit.p[1]);
  out.radius_px = fit.p[2];
  out.contrast_grey = fit.p[4];
  out.residual_sigma = sigma_n > 0 ? fit.rms / sigma_n : 0.0;
  // The disk must be the patch's: inside the window, within the radius bounds, and wholly inside
  // the patch it was fitted on (else the background plane took part of it).
  if (std::abs(centre.x() - start.x()) > half || std::abs(centre.y() - start.y()) > half ||
      fit.p[2] < o.min_radius_px || fit.p[2] > o.max_radius_px ||
      std::max(std::abs(fit.p[0]), std::abs(fit.p[1])) + fit.p[2] + o.margin_blur_widths * fit.p[3] > h + 0.5)
    return out;
  if (sigma_n <= 0) return out;
  if (std::abs(fit.p[4]) < o.min_contrast_sigma * sigma_n) {
    out.status = HoleCentreStatus::LowContrast;
    return out;
  }
  if (out.residual_sigma > o.max_residual_sigma) {
    out.status = HoleCentreStatus::Residual;
    return out;
  }
  const Normal cov = fit.normal.ldlt().solve(Normal::Identity()) * (sigma_n * sigma_n);
  out.centre_std_px = std::sqrt(std::max(cov(0, 0), cov(1, 1)));
  if (!std::isfinite(out.centre_std_px) || out.centre_std_px > o.max_centre_std_px) {
    out.status = HoleCentreStatus::Imprecise;
    return out;
  }
  out.centre = centre;
  out.status = HoleCentreStatus::Refined;
  return out;
}

}  // namespace pm
