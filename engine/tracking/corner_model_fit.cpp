#include "engine/tracking/corner_model_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace pm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double normalPdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(kTwoPi); }

// P(X > dh, Y > dk), standard bivariate normal with correlation r: Genz's BVNU (2004),
// Gauss-Legendre quadrature of Drezner & Wesolowsky's integral in asin(r), with the high-|r|
// expansion of the same paper.
double bivariateUpper(double dh, double dk, double r) {
  if (r == 0.0) return normalCdf(-dh) * normalCdf(-dk);
  static const double w6[3] = {0.1713244923791705, 0.3607615730481384, 0.4679139345726904};
  static const double x6[3] = {0.9324695142031522, 0.6612093864662647, 0.2386191860831970};
  static const double w12[6] = {0.04717533638651177, 0.1069393259953183, 0.1600783285433464,
                                0.2031674267230659, 0.2334925365383547, 0.2491470458134029};
  static const double x12[6] = {0.9815606342467191, 0.9041172563704750, 0.7699026741943050,
                                0.5873179542866171, 0.3678314989981802, 0.1252334085114692};
  static const double w20[10] = {0.01761400713915212, 0.04060142980038694, 0.06267204833410906,
                                 0.08327674157670475, 0.1019301198172404, 0.1181945319615184,
                                 0.1316886384491766, 0.1420961093183821, 0.1491729864726037,
                                 0.1527533871307259};
  static const double x20[10] = {0.9931285991850949, 0.9639719272779138, 0.9122344282513259,
                                 0.8391169718222188, 0.7463319064601508, 0.6360536807265150,
                                 0.5108670019508271, 0.3737060887154196, 0.2277858511416451,
                                 0.07652652113349733};
  const double* w;
  const double* xg;
  int ng;
  if (std::abs(r) < 0.3) { w = w6; xg = x6; ng = 3; }
  else if (std::abs(r) < 0.75) { w = w12; xg = x12; ng = 6; }
  else { w = w20; xg = x20; ng = 10; }
  double h = dh, k = dk, hk = h * k, bvn = 0.0;
  if (std::abs(r) < 0.925) {
    const double hs = (h * h + k * k) / 2.0, asr = std::asin(r) / 2.0;
    for (int i = 0; i < ng; ++i)
      for (double sgn : {-1.0, 1.0}) {
        const double sn = std::sin(asr * (1.0 + sgn * xg[i]));
        bvn += w[i] * std::exp((sn * hk - hs) / (1.0 - sn * sn));
      }
    bvn = bvn * asr / kTwoPi + normalCdf(-h) * normalCdf(-k);
  } else {
    if (r < 0) { k = -k; hk = -hk; }
    if (std::abs(r) < 1.0) {
      const double as = 1.0 - r * r;
      double a = std::sqrt(as);
      const double bs = (h - k) * (h - k);
      const double c = (4.0 - hk) / 8.0, d = (12.0 - hk) / 80.0;
      double asr = -(bs / as + hk) / 2.0;
      if (asr > -100) bvn = a * std::exp(asr) * (1.0 - c * (bs - as) * (1.0 - d * bs) / 3.0 + c * d * as * as);
      if (hk > -100) {
        const double b = std::sqrt(bs);
        const double sp = std::sqrt(kTwoPi) * normalCdf(-b / a);
        bvn -= std::exp(-hk / 2.0) * sp * b * (1.0 - c * bs * (1.0 - d * bs) / 3.0);
      }
      a /= 2.0;
      for (int i = 0; i < ng; ++i)
        for (double sgn : {-1.0, 1.0}) {
          const double xs = std::pow(a * (1.0 + sgn * xg[i]), 2);
          asr = -(bs / xs + hk) / 2.0;
          if (asr > -100) {
            const double sp = 1.0 + c * xs * (1.0 + 5.0 * d * xs);
            const double rs = std::sqrt(1.0 - xs);
            const double ep = std::exp(-(hk / 2.0) * xs / ((1.0 + rs) * (1.0 + rs))) / rs;
            bvn += a * w[i] * std::exp(asr) * (ep - sp);
          }
        }
      bvn = -bvn / kTwoPi;
    }
    if (r > 0) {
      bvn += normalCdf(-std::max(h, k));
    } else if (h >= k) {
      bvn = -bvn;
    } else {
      const double L = h < 0 ? normalCdf(k) - normalCdf(h) : normalCdf(-h) - normalCdf(-k);
      bvn = L - bvn;
    }
  }
  return std::clamp(bvn, 0.0, 1.0);
}

// Parameters: cx, cy, a1, a2, g_in, g_out, sigma.
using Params = Eigen::Matrix<double, 7, 1>;

struct Sample {
  double x, y, v;
};

// Model value and (optionally) its gradient w.r.t. the parameters at one pixel.
double modelAt(const Params& p, double x, double y, Eigen::Matrix<double, 7, 1>* grad) {
  const double vx = x - p[0], vy = y - p[1];
  const double c1 = std::cos(p[2]), s1 = std::sin(p[2]), c2 = std::cos(p[3]), s2 = std::sin(p[3]);
  const double s = p[6];
  // Normals pointing into the wedge: n1 = (-s1, c1), n2 = (s2, -c2).
  const double d1 = -s1 * vx + c1 * vy, d2 = s2 * vx - c2 * vy;
  const double h = d1 / s, k = d2 / s;
  const double beta = p[3] - p[2];
  const double rho = -std::cos(beta), sb = std::sin(beta);
  const double W = bivariateNormalCdf(h, k, rho);
  const double contrast = p[4] - p[5];
  if (grad) {
    const double Wh = normalPdf(h) * normalCdf((k - rho * h) / sb);
    const double Wk = normalPdf(k) * normalCdf((h - rho * k) / sb);
    const double Wr = std::exp(-(h * h - 2 * rho * h * k + k * k) / (2 * sb * sb)) / (kTwoPi * sb);
    const double dh_a1 = (-c1 * vx - s1 * vy) / s, dk_a2 = (c2 * vx + s2 * vy) / s;
    (*grad)[0] = contrast * (Wh * (s1 / s) + Wk * (-s2 / s));
    (*grad)[1] = contrast * (Wh * (-c1 / s) + Wk * (c2 / s));
    (*grad)[2] = contrast * (Wh * dh_a1 - Wr * sb);
    (*grad)[3] = contrast * (Wk * dk_a2 + Wr * sb);
    (*grad)[4] = W;
    (*grad)[5] = 1.0 - W;
    (*grad)[6] = contrast * (Wh * (-h / s) + Wk * (-k / s));
  }
  return p[5] + contrast * W;
}

double bilinear(const cv::Mat& g, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xx, int yy) { return static_cast<double>(g.at<uchar>(yy, xx)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// Initial edge directions and grey levels from the grey profile on a ring around the start
// (averaged over a 2 px wide band, smoothed over ~11 deg): after runs shorter than 30 deg
// (noise, a thin line) are merged into their neighbours, exactly two runs (above / below the mid
// grey) must remain; the one narrower than 180 deg is the wedge.
bool initFromRing(const cv::Mat& g, const Vec2& c, double radius, Params& p) {
  constexpr int kN = 96, kMinRun = 8;  // 3.75 deg per sample
  std::array<double, kN> v{}, sm{};
  for (int i = 0; i < kN; ++i) {
    const double a = kTwoPi * i / kN;
    double s = 0;
    for (double dr : {-1.0, 0.0, 1.0})
      s += bilinear(g, c.x() + (radius + dr) * std::cos(a), c.y() + (radius + dr) * std::sin(a));
    v[i] = s / 3.0;
  }
  for (int i = 0; i < kN; ++i) {
    double s = 0;
    for (int d = -1; d <= 1; ++d) s += v[(i + d + kN) % kN];
    sm[i] = s / 3.0;
  }
  const auto [mn, mx] = std::minmax_element(sm.begin(), sm.end());
  const double mid = (*mn + *mx) / 2.0;
  std::array<bool, kN> above{};
  for (int i = 0; i < kN; ++i) above[i] = sm[i] > mid;
  // Merge short runs (shortest first) until none is left below kMinRun or only two remain.
  for (int pass = 0; pass < kN; ++pass) {
    int first = -1;
    for (int i = 0; i < kN; ++i)
      if (above[i] != above[(i + kN - 1) % kN]) { first = i; break; }
    if (first < 0) return false;  // uniform ring
    int best_start = -1, best_len = kN, runs = 0;
    for (int i = 0; i < kN;) {
      const int s0 = (first + i) % kN;
      int len = 1;
      while (len < kN - i && above[(s0 + len) % kN] == above[s0]) ++len;
      ++runs;
      if (len < best_len) { best_len = len; best_start = s0; }
      i += len;
    }
    if (runs <= 2 || best_len >= kMinRun) break;
    for (int j = 0; j < best_len; ++j) above[(best_start + j) % kN] = !above[(best_start + j) % kN];
  }
  std::vector<double> rises, falls;  // angles where the profile crosses mid (interpolated)
  for (int i = 0; i < kN; ++i) {
    const int j = (i + 1) % kN;
    if (above[i] == above[j]) continue;
    const double t = std::clamp((mid - sm[i]) / (sm[j] - sm[i]), 0.0, 1.0);
    const double a = kTwoPi * (i + (std::isfinite(t) ? t : 0.5)) / kN;
    (above[j] ? rises : falls).push_back(a);
  }
  if (rises.size() != 1 || falls.size() != 1) return false;
  // Above-run: from the rise to the fall (counter-clockwise in angle).
  double above_start = rises[0], above_end = falls[0];
  if (above_end < above_start) above_end += kTwoPi;
  const double above_extent = above_end - above_start;
  double a1, a2;
  bool inside_above;
  if (above_extent < kPi) { a1 = above_start; a2 = above_end; inside_above = true; }
  else { a1 = above_end; a2 = above_start + kTwoPi; inside_above = false; }
  double sum_in = 0, sum_out = 0;
  int n_in = 0, n_out = 0;
  for (int i = 0; i < kN; ++i) {
    if (above[i] == inside_above) { sum_in += v[i]; ++n_in; }
    else { sum_out += v[i]; ++n_out; }
  }
  if (n_in == 0 || n_out == 0) return false;
  p << c.x(), c.y(), a1, a2, sum_in / n_in, sum_out / n_out, 1.5;
  return true;
}

struct LmResult {
  Params p;
  double cost = 0;
  bool converged = false;
  int iterations = 0;
};

template <int N>
struct LmResultN {
  Eigen::Matrix<double, N, 1> p;
  double cost = 0;
  bool converged = false;
  int iterations = 0;
};

// Levenberg-Marquardt (Marquardt's diagonal scaling) for the corner models with N parameters:
// `model(q, x, y, grad)` is the grey level at (x, y) and its gradient, `valid(q)` the physical
// range (steps out of it are refused like steps that raise the cost); the first two parameters
// are the corner, the next `angles` are edge directions (convergence test).
template <int N, typename Model, typename Valid>
LmResultN<N> fitLmN(Eigen::Matrix<double, N, 1> p, const std::vector<Sample>& px, const CornerModelOptions& o,
                    int angles, const Model& model, const Valid& valid) {
  using Vec = Eigen::Matrix<double, N, 1>;
  const auto cost = [&](const Vec& q) {
    double c = 0;
    for (const auto& s : px) {
      const double r = model(q, s.x, s.y, nullptr) - s.v;
      c += r * r;
    }
    return c;
  };
  double lambda = 1e-3, c0 = cost(p);
  bool converged = false;
  int it = 0;
  for (; it < o.max_iterations && !converged; ++it) {
    Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Zero();
    Vec b = Vec::Zero(), grad;
    for (const auto& s : px) {
      const double r = model(p, s.x, s.y, &grad) - s.v;
      A.template selfadjointView<Eigen::Lower>().rankUpdate(grad);
      b += grad * r;
    }
    A = A.template selfadjointView<Eigen::Lower>();
    bool improved = false;
    while (lambda < 1e10) {
      Eigen::Matrix<double, N, N> M = A;
      for (int i = 0; i < N; ++i) M(i, i) += lambda * (A(i, i) + 1e-9);
      const Vec step = M.ldlt().solve(-b);
      const Vec q = p + step;
      if (!step.allFinite() || !valid(q)) {
        lambda *= 4;
        continue;
      }
      const double c1 = cost(q);
      if (c1 < c0) {
        const double moved = step.template head<2>().norm();
        const double turned = step.segment(2, angles).cwiseAbs().maxCoeff();
        p = q;
        lambda = std::max(lambda / 3.0, 1e-7);
        improved = true;
        converged = (moved < o.converge_px && turned < 1e-4) || (c0 - c1) < 1e-10 * c0;
        c0 = c1;
        break;
      }
      lambda *= 4;
    }
    if (!improved) converged = true;  // no descent direction left: a minimum
  }
  return {p, c0, converged, it};
}

// The wedge (7 parameters) on the disk's pixels. Steps that leave the physical range (sigma, the
// opening in (0, 180) deg, grey levels in [0, 255]) are refused like steps that raise the cost.
LmResult fitLm(const Params& p, const std::vector<Sample>& px, const CornerModelOptions& o) {
  const double min_beta = 0.5 * o.min_opening_deg * kPi / 180.0;
  const double max_beta = std::min(kPi - 0.02, 0.5 * (o.max_opening_deg * kPi / 180.0 + kPi));
  const auto valid = [&](const Params& q) {
    const double beta = q[3] - q[2];
    return !(q[6] < 0.2 || q[6] > 2.0 * o.max_sigma_px || beta <= min_beta || beta >= max_beta || q[4] < 0 ||
             q[4] > 255 || q[5] < 0 || q[5] > 255);
  };
  const auto model = [](const Params& q, double x, double y, Params* g) { return modelAt(q, x, y, g); };
  const LmResultN<7> r = fitLmN<7>(p, px, o, 2, model, valid);
  return {r.p, r.cost, r.converged, r.iterations};
}

// A blurred unit wedge W (corner c, edges a < b, blur s) and its gradient w.r.t. (cx, cy, a, b, s).
double unitWedge(double cx, double cy, double a, double b, double s, double x, double y, double* g) {
  Params p;
  p << cx, cy, a, b, 1.0, 0.0, s;
  Eigen::Matrix<double, 7, 1> gr;
  const double w = modelAt(p, x, y, g ? &gr : nullptr);
  if (g) {
    g[0] = gr[0]; g[1] = gr[1]; g[2] = gr[2]; g[3] = gr[3]; g[4] = gr[6];
  }
  return w;
}

// The bevelled corner (a junction in Rohr 1992's sense, as a superposition of blurred wedges):
// skin gOut outside; inside the corner two facets, (a1, am) of grey gA and (am, a2) of grey gB,
// split by the mitre am; the facets end at inner edges parallel to the outer ones, which meet on
// the mitre at c' = c + t (cos am, sin am); beyond them the inner floor gIn. Every region is a
// sum of wedges: facet A = W(c; a1, am) - W(c'; a1, am), and so on.
// Parameters: cx, cy, a1, am, a2, gA, gB, gOut, sigma, t, gIn. With t far beyond the fitted
// disk (and gIn irrelevant) it is the three-sector junction.
using BParams = Eigen::Matrix<double, 11, 1>;

double bevelAt(const BParams& q, double x, double y, BParams* grad) {
  const double cx = q[0], cy = q[1], a1 = q[2], am = q[3], a2 = q[4], s = q[8], t = q[9];
  const double ux = std::cos(am), uy = std::sin(am);
  const double ix = cx + t * ux, iy = cy + t * uy;
  double g1[5] = {}, g2[5] = {}, h1[5] = {}, h2[5] = {};
  const bool d = grad != nullptr;
  const double W1 = unitWedge(cx, cy, a1, am, s, x, y, d ? g1 : nullptr);
  const double W2 = unitWedge(cx, cy, am, a2, s, x, y, d ? g2 : nullptr);
  const bool inner = t < 1e3;  // an inner corner at infinity: the junction alone
  const double V1 = inner ? unitWedge(ix, iy, a1, am, s, x, y, d ? h1 : nullptr) : 0.0;
  const double V2 = inner ? unitWedge(ix, iy, am, a2, s, x, y, d ? h2 : nullptr) : 0.0;
  const double kA = q[5] - q[7], kB = q[6] - q[7], kI = q[10] - q[7];
  const double cV1 = kI - kA, cV2 = kI - kB;
  if (d) {
    BParams& G = *grad;
    const double vx = cV1 * h1[0] + cV2 * h2[0], vy = cV1 * h1[1] + cV2 * h2[1];  // d/dc'
    G[0] = kA * g1[0] + kB * g2[0] + vx;
    G[1] = kA * g1[1] + kB * g2[1] + vy;
    G[2] = kA * g1[2] + cV1 * h1[2];
    G[3] = kA * g1[3] + kB * g2[2] + cV1 * h1[3] + cV2 * h2[2] + t * (-uy * vx + ux * vy);
    G[4] = kB * g2[3] + cV2 * h2[3];
    G[5] = W1 - V1;
    G[6] = W2 - V2;
    G[7] = 1.0 - W1 - W2;
    G[8] = kA * g1[4] + kB * g2[4] + cV1 * h1[4] + cV2 * h2[4];
    G[9] = ux * vx + uy * vy;
    G[10] = V1 + V2;
  }
  return q[7] + kA * (W1 - V1) + kB * (W2 - V2) + kI * (V1 + V2);
}

// The junction fits (t at infinity: 9 free parameters) started from a converged wedge `w`: the
// second sector on either side of the wedge, as wide as the wedge (a mitred band corner: two
// equal facets), its grey the image's mean over that sector away from the vertex. Then the
// bevel (all 11) from the best junction with the inner corner at a few distances along the
// mitre. Each is kept only when it lowers the cost by junction_min_cost_drop noise variances.
struct ModelChoice {
  BParams p;
  double cost = HUGE_VAL;
  int kind = 0;  // 0 wedge, 1 junction, 2 bevel
  int iterations = 0;
};

ModelChoice fitJunctionAndBevel(const Params& w, double wedge_cost, const std::vector<Sample>& px, double R,
                                double noise, const CornerModelOptions& o) {
  ModelChoice out;
  out.cost = wedge_cost;
  const double min_sector = o.junction_min_sector_deg * kPi / 180.0;
  const double max_union = o.max_opening_deg * kPi / 180.0;
  const double drop = o.junction_min_cost_drop * noise * noise;
  auto valid = [&](const BParams& q, bool bevel) {
    return q[8] >= 0.2 && q[8] <= 2.0 * o.max_sigma_px && q[3] - q[2] > min_sector && q[4] - q[3] > min_sector &&
           q[3] - q[2] < kPi - 0.02 && q[4] - q[3] < kPi - 0.02 && q[4] - q[2] < max_union &&
           (q.segment<4>(5).array() >= -1e-9).all() && q[5] <= 255 && q[6] <= 255 && q[7] <= 255 &&
           (!bevel || (q[9] >= o.bevel_min_inner_px && q[10] >= 0 && q[10] <= 255));
  };
  // The junction: t fixed at infinity (its two parameters are not fitted).
  using JParams = Eigen::Matrix<double, 9, 1>;
  const auto toB = [](const JParams& j) {
    BParams b;
    b << j, 1e9, j[7];
    return b;
  };
  const auto jmodel = [&](const JParams& j, double x, double y, JParams* g) {
    BParams G;
    const double v = bevelAt(toB(j), x, y, g ? &G : nullptr);
    if (g) *g = G.head<9>();
    return v;
  };
  const auto jvalid = [&](const JParams& j) { return valid(toB(j), false); };
  const double beta = w[3] - w[2];
  LmResultN<9> bj{JParams::Zero(), HUGE_VAL, false, 0};
  int its = 0;
  for (int side : {1, -1}) {
    const double lo = side > 0 ? w[3] : w[2] - beta, hi = side > 0 ? w[3] + beta : w[2];
    if ((side > 0 ? hi - w[2] : w[3] - lo) >= max_union) continue;
    double sum = 0;
    int n = 0;
    for (const auto& s : px) {
      double a = std::atan2(s.y - w[1], s.x - w[0]);
      while (a < lo) a += kTwoPi;
      while (a >= lo + kTwoPi) a -= kTwoPi;
      if (a < hi && std::hypot(s.x - w[0], s.y - w[1]) > 2.0 * w[6]) { sum += s.v; ++n; }
    }
    const double g2 = n > 0 ? sum / n : w[5];
    JParams q;
    if (side > 0) q << w[0], w[1], w[2], w[3], hi, w[4], g2, w[5], w[6];
    else q << w[0], w[1], lo, w[2], w[3], g2, w[4], w[5], w[6];
    const LmResultN<9> r = fitLmN<9>(q, px, o, 3, jmodel, jvalid);
    its += r.iterations;
    if (r.converged && r.cost < bj.cost) bj = r;
  }
  out.iterations = its;
  if (!std::isfinite(bj.cost) || wedge_cost - bj.cost <= drop) return out;
  out.p = toB(bj.p);
  out.cost = bj.cost;
  out.kind = 1;
  if (!o.bevel) return out;
  const auto bmodel = [](const BParams& q, double x, double y, BParams* g) { return bevelAt(q, x, y, g); };
  const auto bvalid = [&](const BParams& q) { return valid(q, true); };
  LmResultN<11> bb{BParams::Zero(), HUGE_VAL, false, 0};
  for (double f : {0.5, 1.0, 1.5}) {
    BParams q = out.p;
    q[9] = std::max(o.bevel_min_inner_px + 0.5, f * R);
    q[10] = q[7];
    const LmResultN<11> r = fitLmN<11>(q, px, o, 3, bmodel, bvalid);
    out.iterations += r.iterations;
    if (r.converged && r.cost < bb.cost) bb = r;
  }
  if (std::isfinite(bb.cost) && out.cost - bb.cost > drop) {
    out.p = bb.p;
    out.cost = bb.cost;
    out.kind = 2;
  }
  return out;
}

}  // namespace

const char* cornerModelStatusName(CornerModelStatus s) {
  switch (s) {
    case CornerModelStatus::Refined: return "refined";
    case CornerModelStatus::Disabled: return "disabled";
    case CornerModelStatus::OutsideImage: return "outside_image";
    case CornerModelStatus::NoWedge: return "no_wedge";
    case CornerModelStatus::NotConverged: return "not_converged";
    case CornerModelStatus::Sharp: return "sharp";
    case CornerModelStatus::BadResidual: return "bad_residual";
    case CornerModelStatus::LowContrast: return "low_contrast";
    case CornerModelStatus::TooFar: return "too_far";
    case CornerModelStatus::Unpaired: return "unpaired";
    case CornerModelStatus::Transferred: return "transferred";
  }
  return "?";
}

double bivariateNormalCdf(double h, double k, double rho) {
  if (!std::isfinite(h) || !std::isfinite(k)) {
    if (h == -HUGE_VAL || k == -HUGE_VAL) return 0.0;
    if (h == HUGE_VAL && k == HUGE_VAL) return 1.0;
    if (h == HUGE_VAL) return normalCdf(k);
    if (k == HUGE_VAL) return normalCdf(h);
    return 0.0;
  }
  return bivariateUpper(-h, -k, rho);
}

double wedgeModelValue(const Vec2& x, const Vec2& corner, double a1, double a2, double grey_inside,
                       double grey_outside, double sigma) {
  Params p;
  p << corner.x(), corner.y(), a1, a2, grey_inside, grey_outside, sigma;
  return modelAt(p, x.x(), x.y(), nullptr);
}

CornerModelFit fitCornerModel(const cv::Mat& g, const Vec2& start, const Vec2& window_center, double window_half,
                              double noise_sigma, const CornerModelOptions& o) {
  CornerModelFit out;
  out.point = start;
  if (!o.enabled) return out;
  out.status = CornerModelStatus::OutsideImage;
  const double R = std::max(o.radius_px, 3.5);
  if (g.type() != CV_8UC1 || !std::isfinite(start.x()) || !std::isfinite(start.y()) ||
      start.x() - R < 1 || start.y() - R < 1 || start.x() + R > g.cols - 2 || start.y() + R > g.rows - 2)
    return out;
  Params p;
  out.status = CornerModelStatus::NoWedge;
  // The ring (and its 1 px band) stays inside the disk checked above.
  if (!initFromRing(g, start, std::clamp(o.ring_radius_px, 2.0, R - 1.5), p)) return out;

  std::vector<Sample> px;
  for (int y = static_cast<int>(std::ceil(start.y() - R)); y <= static_cast<int>(std::floor(start.y() + R)); ++y)
    for (int x = static_cast<int>(std::ceil(start.x() - R)); x <= static_cast<int>(std::floor(start.x() + R)); ++x)
      if (std::hypot(x - start.x(), y - start.y()) <= R)
        px.push_back({static_cast<double>(x), static_cast<double>(y), static_cast<double>(g.at<uchar>(y, x))});

  // Starts: the ring's wedge with its corner at the start point and moved along the wedge's
  // bisector by +-bisector_start_px (blur moves cornerSubPix into the wedge; a click or a
  // corner of the blurred tip can lie beyond the vertex). The converged fit of least cost wins.
  const double bis = 0.5 * (p[2] + p[3]);
  LmResult best{p, HUGE_VAL, false, 0};
  for (double t : {0.0, -o.bisector_start_px, o.bisector_start_px}) {
    Params q = p;
    q[0] += t * std::cos(bis);
    q[1] += t * std::sin(bis);
    const LmResult r = fitLm(q, px, o);
    if (r.converged && r.cost < best.cost) best = r;
    // A clearly sharp corner (the usual case) needs no other start: its corner is not used.
    if (t == 0.0 && r.converged && r.p[6] < 0.8 * o.min_sigma_px) break;
    if (t == 0.0 && !r.converged) {
      best.iterations = r.iterations;
      best.p = r.p;
    }
  }
  p = best.p;
  // A wide blur's profile reaches beyond the disk: refit once on a disk of 3 sigma + 1.5 px
  // around the fitted corner (up to max_radius_px, inside the image) so both plateaus are seen.
  if (std::isfinite(best.cost) && 3.0 * p[6] + 1.5 > R && o.max_radius_px > R) {
    const double R2 = std::min(o.max_radius_px, 3.0 * p[6] + 1.5);
    const Vec2 c(p[0], p[1]);
    if (c.x() - R2 >= 1 && c.y() - R2 >= 1 && c.x() + R2 <= g.cols - 2 && c.y() + R2 <= g.rows - 2) {
      std::vector<Sample> wide;
      for (int y = static_cast<int>(std::ceil(c.y() - R2)); y <= static_cast<int>(std::floor(c.y() + R2)); ++y)
        for (int x = static_cast<int>(std::ceil(c.x() - R2)); x <= static_cast<int>(std::floor(c.x() + R2)); ++x)
          if (std::hypot(x - c.x(), y - c.y()) <= R2)
            wide.push_back({static_cast<double>(x), static_cast<double>(y), static_cast<double>(g.at<uchar>(y, x))});
      const LmResult r = fitLm(p, wide, o);
      if (r.converged) {
        best = r;
        p = r.p;
        px.swap(wide);
      }
    }
  }
  // A third region at the vertex (the mitred band corner: skin and two sloping facets) and the
  // facets' inner edges (CornerModelOptions::junction, bevel): each replaces the simpler model
  // when it explains significantly more than its two extra parameters' worth of noise.
  double contrast = std::abs(p[4] - p[5]);
  bool junction = false;
  int nparams = 7;
  const double noise = std::max(noise_sigma, o.min_noise_grey);
  // A clearly sharp corner keeps cornerSubPix whatever the model (as above): no extension.
  if (o.junction && std::isfinite(best.cost) && p[6] >= 0.8 * o.min_sigma_px) {
    const double Rfit = std::sqrt(static_cast<double>(px.size()) / kPi);
    const ModelChoice m = fitJunctionAndBevel(p, best.cost, px, Rfit, noise, o);
    best.iterations += m.iterations;
    if (m.kind > 0) {
      junction = true;
      nparams = m.kind == 1 ? 9 : 11;
      best.cost = m.cost;
      p << m.p[0], m.p[1], m.p[2], m.p[4], m.p[5], m.p[7], m.p[8];
      contrast = std::max(std::abs(m.p[5] - m.p[7]), std::abs(m.p[6] - m.p[7]));
      out.junction_grey = m.p[6];
      out.junction_angle_rad = m.p[3];
      out.inner_corner_px = m.kind == 2 ? m.p[9] : 0.0;
    }
  }
  out.junction = junction;
  const bool converged = std::isfinite(best.cost);
  const double c0 = converged ? best.cost : 0.0;
  const int it = best.iterations;
  out.iterations = it;
  out.corner = p.head<2>();
  out.edge_angle_rad[0] = p[2];
  out.edge_angle_rad[1] = p[3];
  out.grey_inside = p[4];
  out.grey_outside = p[5];
  out.sigma_px = p[6];
  out.residual_rms = std::sqrt(c0 / std::max<double>(1.0, static_cast<double>(px.size()) - nparams));
  const double opening = (p[3] - p[2]) * 180.0 / kPi;
  if (!converged || p[6] > o.max_sigma_px) out.status = CornerModelStatus::NotConverged;
  else if (opening < o.min_opening_deg || opening > o.max_opening_deg) out.status = CornerModelStatus::NoWedge;
  else if (contrast < o.min_contrast_ratio * noise) out.status = CornerModelStatus::LowContrast;
  else if (out.residual_rms > o.max_residual_ratio * noise) out.status = CornerModelStatus::BadResidual;
  else if (p[6] < o.min_sigma_px) out.status = CornerModelStatus::Sharp;
  else if ((out.corner - start).norm() > o.max_shift_px ||
           std::abs(out.corner.x() - window_center.x()) > window_half ||
           std::abs(out.corner.y() - window_center.y()) > window_half)
    out.status = CornerModelStatus::TooFar;
  else {
    out.status = CornerModelStatus::Refined;
    out.point = out.corner;
  }
  return out;
}

}  // namespace pm
