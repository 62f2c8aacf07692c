#include "engine/tracking/silhouette_edge_run.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace pm {
namespace {

double phiCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
double phiPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); }

// n(theta) . (x - start) = rho, x relative to the start point.
struct Line {
  double rho = 0.0, theta = 0.0;
  Vec2 n() const { return {std::cos(theta), std::sin(theta)}; }
  Vec2 dn() const { return {-std::sin(theta), std::cos(theta)}; }
};

bool intersect(const Line& a, const Line& b, Vec2* v) {
  Eigen::Matrix2d m;
  m << a.n().transpose(), b.n().transpose();
  if (std::abs(m.determinant()) < 1e-6) return false;
  *v = m.inverse() * Vec2(a.rho, b.rho);
  return true;
}

struct EdgePixel {
  Vec2 p;        // relative to the start point
  double i, b;   // image and background grey
  int seg;       // segment index along the run
  double a;      // along-edge coordinate from the segment's centre
  double q;      // half the squared along-edge distance from the vertex (the curvature's lever)
};

// One edge's state: its line, blur, across slope, and per segment the panel's offset and slope.
struct Edge {
  Line line;
  double s = 1.0, h = 0.0;
  double theta_seed = 0.0;  // the seed's direction (prior, SilhouetteEdgeRunOptions::seed_direction_std_deg)
  double kappa = 0.0;  // curvature of the edge's image (1/px), free from kCurvedFrom segments on
  std::vector<double> c, g;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e6;  // (rho, theta, kappa)
  double sse = 0.0;
  int pixels = 0;
  int segments = 0;
  bool inside = true;  // the fitted step stayed within the band of its pixels
  double contrast_sum = 0.0;
  int contrast_n = 0;
};

struct Geometry {
  Vec2 vertex, t;  // vertex and the arm's direction (away from the vertex, along the panel side)
  double a_min = 0.0;
};

// The arm of `e` lies on the panel side of `other`; its first usable pixels are band + 2 blur
// from the other line (beyond its blurred step) for every across offset within the band.
bool geometry(const Line& e, const Line& other, double band, double blur, Geometry* g) {
  if (!intersect(e, other, &g->vertex)) return false;
  g->t = e.dn();
  const double side = other.n().dot(g->t);
  if (side < 0) g->t = -g->t;
  const double sin_o = std::abs(side);
  if (sin_o < 0.2) return false;
  g->a_min = (band + 2.0 * blur + band * std::abs(other.n().dot(e.n()))) / sin_o;
  return true;
}

// Pixels of segments [first, last) of the edge (`line` bent by `kappa`) next to `other`; false when
// the segments' box leaves the image.
bool collect(const cv::Mat& grey, const cv::Mat& bg, const Vec2& start, const Line& line, double kappa,
             const Line& other, double blur, int first, int last, const SilhouetteEdgeRunOptions& o, std::vector<EdgePixel>* out) {
  Geometry geo;
  if (!geometry(line, other, o.band_px, blur, &geo)) return false;
  const Vec2 n = line.n();
  const double a0 = geo.a_min + first * o.segment_px, a1 = geo.a_min + last * o.segment_px;
  const Vec2 base = geo.vertex + n * (line.rho - n.dot(geo.vertex));  // on the line
  Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
  for (double a : {a0, a1})
    for (double d : {-o.band_px, o.band_px}) {
      const Vec2 c = start + base + geo.t * a + n * (d + kappa * 0.5 * a * a);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  const int x0 = static_cast<int>(std::floor(lo.x())), x1 = static_cast<int>(std::ceil(hi.x()));
  const int y0 = static_cast<int>(std::floor(lo.y())), y1 = static_cast<int>(std::ceil(hi.y()));
  if (x0 < 0 || y0 < 0 || x1 >= grey.cols || y1 >= grey.rows) return false;
  const Vec2 no = other.n();
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Vec2 p = Vec2(x, y) - start;
      const double a = geo.t.dot(p - geo.vertex);  // along the edge from the vertex
      const double d = n.dot(p) - line.rho - kappa * 0.5 * a * a;
      if (std::abs(d) > o.band_px) continue;
      if (no.dot(p) - other.rho < o.band_px + 2.0 * blur) continue;
      if (a < a0 || a >= a1) continue;
      const int seg = static_cast<int>(std::floor((a - geo.a_min) / o.segment_px));
      const double centre = geo.a_min + (seg + 0.5) * o.segment_px;
      out->push_back({p, double(grey.at<uchar>(y, x)), double(bg.at<uchar>(y, x)), seg - first, a - centre,
                      0.5 * a * a});
    }
  return !out->empty();
}

// Segments from which the edge's curvature is fitted: two segments fit any line, and the third
// is tested against the line of the first two; from then on the run may bend with a constant
// curvature (the fender's outline lies on a doubly curved sheet, its image bends by ~1 px over a
// 60 px run, which a straight line would carry to the vertex as ~0.5 px).
constexpr int kCurvedFrom = 3;
// Likewise the direction and the blur are free from two segments on (the direction with the
// seed's as a prior): one segment fixes an offset, its 8 px are a short lever for the direction at
// the 2-3 sigma_n next to a faint vertex. The across slope of the panel's grey is free with the
// curvature (a free slope lets a plane mimic a faint step over a short run).
constexpr int kTurnedFrom = 2;

// Gauss-Newton (Levenberg-Marquardt damped) of one edge over `px`. `fixed_shape`: only rho and the
// panel's grey move (the straightness test's segment offset); otherwise rho, theta, s, h and,
// from kCurvedFrom segments on, kappa too. Parameters: rho, theta, s, h, kappa, then (c, g) per
// segment.
void fitEdge(const std::vector<EdgePixel>& px, int segments, Edge* e, bool fixed_shape, double noise,
             const SilhouetteCornerOptions& co, const SilhouetteEdgeRunOptions& o) {
  constexpr int kShape = 5;
  const int np = kShape + 2 * segments;
  const bool curved = !fixed_shape && segments >= kCurvedFrom;
  const bool turned = !fixed_shape && segments >= kTurnedFrom;
  const double theta0 = e->theta_seed;
  const double sd = std::max(1e-3, o.seed_direction_std_deg * M_PI / 180.0);
  const double prior_weight = noise * noise / (sd * sd);
  e->c.resize(static_cast<size_t>(segments), 0.0);
  e->g.resize(static_cast<size_t>(segments), 0.0);
  // Panel grey seeds: the mean image grey on the panel side of each new segment.
  for (int j = 0; j < segments; ++j) {
    double sum = 0;
    int n = 0;
    for (const auto& v : px)
      if (v.seg == j && e->line.n().dot(v.p) - e->line.rho - e->kappa * v.q > 2.0) sum += v.i, ++n;
    if (n > 0 && e->c[static_cast<size_t>(j)] == 0.0) e->c[static_cast<size_t>(j)] = sum / n;
  }
  auto evaluate = [&](const Edge& q, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr) {
    double sse = 0;
    if (jtj) {
      jtj->setZero(np, np);
      jtr->setZero(np);
    }
    Eigen::VectorXd j(np);
    const Vec2 n = q.line.n(), dn = q.line.dn();
    for (const auto& v : px) {
      const double d = n.dot(v.p) - q.line.rho - q.kappa * v.q, u = d / q.s;
      const size_t k = static_cast<size_t>(v.seg);
      const double panel = q.c[k] + q.g[k] * v.a + q.h * d;
      const double w = phiCdf(u), dw = phiPdf(u);
      const double r = v.i - (v.b + w * (panel - v.b));
      sse += r * r;
      if (!jtj) continue;
      j.setZero();
      // d model / d d (through the step and the across slope), then the chain to each parameter.
      const double dm_dd = dw / q.s * (panel - v.b) + w * q.h;
      j[0] = -dm_dd;
      j[1] = dm_dd * dn.dot(v.p);
      j[2] = dw * (-u / q.s) * (panel - v.b);
      j[3] = w * d;
      j[4] = -dm_dd * v.q;
      j[kShape + 2 * v.seg] = w;
      j[kShape + 1 + 2 * v.seg] = w * v.a;
      *jtj += j * j.transpose();
      *jtr += j * r;
    }
    if (jtj) {
      auto fix = [&](int k) {
        jtj->row(k).setZero();
        jtj->col(k).setZero();
        (*jtj)(k, k) = 1.0;
        (*jtr)[k] = 0.0;
      };
      if (!turned) {
        fix(1);
        fix(2);
      } else {
        // The seed direction as a measurement of the direction (MAP): weight sigma_n^2 / sigma^2.
        const double w = prior_weight;
        (*jtj)(1, 1) += w;
        (*jtr)[1] += w * (theta0 - q.line.theta);
      }
      if (!curved) {
        fix(3);
        fix(4);
      }
    }
    return sse + (turned ? prior_weight * (q.line.theta - theta0) * (q.line.theta - theta0) : 0.0);
  };
  auto apply = [&](const Edge& q, const Eigen::VectorXd& step) {
    Edge t = q;
    t.line.rho += step[0];
    t.line.theta += step[1];
    t.s = std::clamp(q.s + step[2], co.min_blur_px, co.max_blur_px);
    t.h += step[3];
    t.kappa += step[4];
    for (int k = 0; k < segments; ++k) {
      t.c[static_cast<size_t>(k)] += step[kShape + 2 * k];
      t.g[static_cast<size_t>(k)] += step[kShape + 1 + 2 * k];
    }
    return t;
  };
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  const double rho0 = e->line.rho;
  double cost = evaluate(*e, &jtj, &jtr);
  double lambda = 1e-3;
  for (int it = 0; it < o.max_iterations; ++it) {
    Eigen::MatrixXd a = jtj;
    a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-9);
    const Eigen::VectorXd step = a.ldlt().solve(jtr);
    if (!step.allFinite()) break;
    const Edge t = apply(*e, step);
    const double ct = evaluate(t, nullptr, nullptr);
    if (ct < cost) {
      const bool small = std::abs(step[0]) < 1e-4 && std::abs(step[1]) < 1e-6;
      *e = t;
      cost = evaluate(*e, &jtj, &jtr);
      lambda = std::max(lambda / 10.0, 1e-9);
      if (small) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  // The step must stay inside the band its pixels were collected in (else the data hold no step).
  e->inside = std::abs(e->line.rho - rho0) <= o.band_px - 2.0 * e->s;
  e->sse = cost - (turned ? prior_weight * (e->line.theta - theta0) * (e->line.theta - theta0) : 0.0);
  e->pixels = static_cast<int>(px.size());
  e->segments = segments;
  const int free_params = 2 * segments + 1 + (turned ? 2 : 0) + (curved ? 2 : 0);
  const double dof = std::max(1.0, static_cast<double>(px.size()) - free_params);
  const double scale = std::max(std::sqrt(cost / dof), noise);
  const Eigen::MatrixXd cov = jtj.ldlt().solve(Eigen::MatrixXd::Identity(np, np)) * (scale * scale);
  const int idx[3] = {0, 1, 4};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e->cov(r, c) = cov(idx[r], idx[c]);
  // Fixed parameters carry no variance (their identity rows are not a covariance).
  if (!turned) {
    e->cov.row(1).setZero();
    e->cov.col(1).setZero();
  }
  if (!curved) {
    e->cov.row(2).setZero();
    e->cov.col(2).setZero();
  }
  e->contrast_sum = 0;
  e->contrast_n = 0;
  const Vec2 n = e->line.n();
  for (const auto& v : px) {
    const double d = n.dot(v.p) - e->line.rho - e->kappa * v.q, w = phiCdf(d / e->s);
    if (w <= 0.2 || w >= 0.8) continue;
    const size_t k = static_cast<size_t>(v.seg);
    e->contrast_sum += std::abs(e->c[k] + e->g[k] * v.a + e->h * d - v.b);
    ++e->contrast_n;
  }
}

// Grows edge `e` next to `other` from one segment while the next segment continues it.
bool growEdge(const cv::Mat& grey, const cv::Mat& bg, const Vec2& start, Edge* e, const Line& other, double noise,
              const SilhouetteCornerOptions& co, const SilhouetteEdgeRunOptions& o) {
  const int max_segments = std::max(1, static_cast<int>(std::floor(o.max_run_px / o.segment_px)));
  std::vector<EdgePixel> px;
  if (!collect(grey, bg, start, e->line, e->kappa, other, e->s, 0, 1, o, &px)) return false;
  fitEdge(px, 1, e, false, noise, co, o);
  if (!e->inside) return false;
  for (int m = 1; m < max_segments; ++m) {
    // The next segment's pixels around the run so far, fitted alone for its own edge offset.
    std::vector<EdgePixel> next;
    if (!collect(grey, bg, start, e->line, e->kappa, other, e->s, m, m + 1, o, &next)) break;
    Edge seg = *e;
    seg.c.assign(1, 0.0);
    seg.g.assign(1, 0.0);
    fitEdge(next, 1, &seg, true, noise, co, o);
    if (!seg.inside) break;
    const double seg_dof = std::max(1.0, static_cast<double>(next.size()) - 3.0);
    if (m >= kTurnedFrom && std::sqrt(seg.sse / seg_dof) > co.max_residual_sigma * noise)
      break;  // not background + panel edge
    // Offset at the segment's centre: the segment's fit against the run's prediction, with both
    // variances (the run's from its (rho, theta, kappa) covariance at that point).
    Geometry geo;
    if (!geometry(e->line, other, o.band_px, e->s, &geo)) break;
    const double a_c = geo.a_min + (m + 0.5) * o.segment_px;
    const Vec2 centre = geo.vertex + geo.t * a_c;
    const Eigen::RowVector3d jl(-1.0, e->line.dn().dot(centre), -0.5 * a_c * a_c);
    const double var = seg.cov(0, 0) + jl * e->cov * jl.transpose();
    const double offset = seg.line.rho - e->line.rho;
    // The second segment is not tested (here or for its residual above): with the first alone the
    // direction is the seed's, and two segments always fit a line; from the third on the run must
    // continue itself.
    if (m >= kTurnedFrom && (!(var > 0) || std::abs(offset) > o.straight_sigma * std::sqrt(var)))
      break;  // the edge bends or ends
    std::vector<EdgePixel> all;
    if (!collect(grey, bg, start, e->line, e->kappa, other, e->s, 0, m + 1, o, &all)) break;
    Edge grown = *e;
    grown.c.push_back(seg.c[0]);
    grown.g.push_back(seg.g[0]);
    fitEdge(all, m + 1, &grown, false, noise, co, o);
    if (!grown.inside) break;
    *e = grown;
  }
  return true;
}

}  // namespace

SilhouetteCornerResult refineSilhouetteEdgeRun(const cv::Mat& grey, const cv::Mat& bg, const Vec2& start,
                                               double half, double noise, const SilhouetteCornerOptions& co,
                                               const SilhouetteEdgeRunOptions& o, bool start_is_corner,
                                               const double normal_rad[2], double blur_px) {
  SilhouetteCornerResult out{start};
  if (!o.enabled) return out;
  out.status = SilhouetteCornerStatus::OutsideImage;
  if (grey.empty() || grey.type() != CV_8UC1 || bg.type() != CV_8UC1 || grey.size() != bg.size() || !start.allFinite() ||
      noise <= 0 || o.segment_px <= 0 || o.band_px <= 0)
    return out;
  out.status = SilhouetteCornerStatus::NoFit;
  const double blur = std::clamp(blur_px > 0 ? blur_px : 1.0, co.min_blur_px, co.max_blur_px);
  Edge e[2];
  for (int k = 0; k < 2; ++k) {
    e[k].line.theta = e[k].theta_seed = normal_rad[k];
    e[k].s = blur;
  }
  // Each edge grown next to the other's line, then each refitted over its final run next to the
  // other's final line (the exclusion zone and the segments' places follow the lines).
  if (!growEdge(grey, bg, start, &e[0], e[1].line, noise, co, o)) return out;
  if (!growEdge(grey, bg, start, &e[1], e[0].line, noise, co, o)) return out;
  for (int k = 0; k < 2; ++k) {
    std::vector<EdgePixel> px;
    if (!collect(grey, bg, start, e[k].line, e[k].kappa, e[1 - k].line, e[k].s, 0, e[k].segments, o, &px))
      return out;
    fitEdge(px, e[k].segments, &e[k], false, noise, co, o);
    if (!e[k].inside) return out;
  }
  Vec2 v;
  if (!intersect(e[0].line, e[1].line, &v)) return out;
  for (int k = 0; k < 2; ++k) {
    out.normal_rad[k] = e[k].line.theta;
    out.run_px[k] = e[k].segments * o.segment_px;
  }
  out.blur_px = 0.5 * (e[0].s + e[1].s);
  const double normals = std::acos(std::clamp(std::cos(e[0].line.theta - e[1].line.theta), -1.0, 1.0));
  out.angle_deg = 180.0 - normals * 180.0 / M_PI;
  if (!v.allFinite() || std::abs(v.x()) > half || std::abs(v.y()) > half || out.angle_deg < co.min_angle_deg ||
      out.angle_deg > 180.0 - co.min_angle_deg || std::min(e[0].segments, e[1].segments) < o.min_segments)
    return out;
  const int contrast_n = e[0].contrast_n + e[1].contrast_n;
  if (contrast_n == 0) return out;
  out.contrast_sigma = (e[0].contrast_sum + e[1].contrast_sum) / contrast_n / noise;
  const double dof = std::max(1.0, double(e[0].pixels + e[1].pixels) - (8 + 2 * (e[0].segments + e[1].segments)));
  out.residual_sigma = std::sqrt((e[0].sse + e[1].sse) / dof) / noise;
  if (out.contrast_sigma < co.min_contrast_sigma) {
    out.status = SilhouetteCornerStatus::LowContrast;
    return out;
  }
  if (out.residual_sigma > co.max_residual_sigma) {
    out.status = SilhouetteCornerStatus::Residual;
    return out;
  }
  // Vertex covariance: [n1; n2] v = [rho1; rho2], so dv = A^-1 (e_k (drho_k - dn_k . v dtheta_k)).
  Eigen::Matrix2d a;
  a << e[0].line.n().transpose(), e[1].line.n().transpose();
  const Eigen::Matrix2d ai = a.inverse();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 2; ++k) {
    Eigen::Matrix2d j = Eigen::Matrix2d::Zero();  // d v / d (rho_k, theta_k)
    j.col(0) = ai.col(k);
    j.col(1) = -ai.col(k) * e[k].line.dn().dot(v);
    cov += j * e[k].cov.topLeftCorner<2, 2>() * j.transpose();
  }
  out.vertex_std_px = std::sqrt(std::max(cov(0, 0), cov(1, 1)));
  if (!std::isfinite(out.vertex_std_px) ||
      out.vertex_std_px > (start_is_corner ? co.max_vertex_std_px : co.max_vertex_std_click_px)) {
    out.status = SilhouetteCornerStatus::Imprecise;
    return out;
  }
  out.vertex = start + v;
  out.status = SilhouetteCornerStatus::Refined;
  return out;
}

}  // namespace pm
