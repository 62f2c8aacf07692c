#include "engine/tracking/corner_edge_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace pm {

const char* cornerEdgeStatusName(CornerEdgeStatus s) {
  switch (s) {
    case CornerEdgeStatus::Refined: return "refined";
    case CornerEdgeStatus::Disabled: return "disabled";
    case CornerEdgeStatus::OutsideImage: return "outside_image";
    case CornerEdgeStatus::FewEdgels: return "few_edgels";
    case CornerEdgeStatus::NoSecondLine: return "no_second_line";
    case CornerEdgeStatus::NearParallel: return "near_parallel";
    case CornerEdgeStatus::TooFar: return "too_far";
    case CornerEdgeStatus::ThroughLine: return "through_line";
  }
  return "unknown";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Edgel {
  Vec2 p;    // sub-pixel position on the edge, image pixels
  Vec2 n;    // unit gradient direction (dark -> bright)
  double m;  // gradient magnitude, grey levels per px
};

// Line n . x = d with unit normal n (the edge's gradient polarity).
struct Line {
  Vec2 n;
  double d = 0.0;
  std::vector<int> inliers;
  double score = 0.0;
};

// Gradient of a float patch: Sobel 3x3 normalised to grey levels per pixel.
struct Gradient {
  cv::Mat gx, gy, mag;
  cv::Point origin;  // image coordinates of the patch's pixel (0, 0)

  double magAt(double x, double y) const {  // bilinear, image coordinates; -1 outside
    const double u = x - origin.x, v = y - origin.y;
    const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
    if (i < 0 || j < 0 || i + 1 >= mag.cols || j + 1 >= mag.rows) return -1.0;
    const double a = u - i, b = v - j;
    const auto at = [&](int jj, int ii) { return static_cast<double>(mag.at<float>(jj, ii)); };
    return (1 - b) * ((1 - a) * at(j, i) + a * at(j, i + 1)) + b * ((1 - a) * at(j + 1, i) + a * at(j + 1, i + 1));
  }
};

std::optional<Gradient> gradientAround(const cv::Mat& grey, const Vec2& c, int half) {
  const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
  const cv::Rect r(cx - half, cy - half, 2 * half + 1, 2 * half + 1);
  if ((r & cv::Rect(0, 0, grey.cols, grey.rows)) != r) return std::nullopt;
  Gradient g;
  g.origin = r.tl();
  cv::Mat f;
  grey(r).convertTo(f, CV_32F);
  cv::Sobel(f, g.gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(f, g.gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::magnitude(g.gx, g.gy, g.mag);
  return g;
}

// Sub-pixel gradient-magnitude maxima along the gradient direction in the annulus around c.
std::vector<Edgel> edgelsAround(const Gradient& g, const Vec2& c, const CornerEdgeOptions& o) {
  const auto inAnnulus = [&](const Vec2& p, double slack) {
    const double r = (p - c).norm();
    return r >= o.inner_radius_px - slack && r <= o.outer_radius_px + slack;
  };
  double strongest = 0.0;
  // The patch border has replicated (wrong) gradients: only pixels with a full 3x3 support.
  for (int j = 1; j + 1 < g.mag.rows; ++j)
    for (int i = 1; i + 1 < g.mag.cols; ++i)
      if (inAnnulus(Vec2(g.origin.x + i, g.origin.y + j), 0.0))
        strongest = std::max(strongest, static_cast<double>(g.mag.at<float>(j, i)));
  const double threshold = std::max(o.min_gradient, o.min_gradient_ratio * strongest);
  std::vector<Edgel> out;
  for (int j = 1; j + 1 < g.mag.rows; ++j)
    for (int i = 1; i + 1 < g.mag.cols; ++i) {
      const Vec2 p(g.origin.x + i, g.origin.y + j);
      if (!inAnnulus(p, 1.0)) continue;
      const double m = g.mag.at<float>(j, i);
      if (m < threshold) continue;
      const Vec2 n = Vec2(g.gx.at<float>(j, i), g.gy.at<float>(j, i)) / m;
      const double ahead = g.magAt(p.x() + n.x(), p.y() + n.y());
      const double behind = g.magAt(p.x() - n.x(), p.y() - n.y());
      if (ahead < 0 || behind < 0) continue;
      if (m < ahead || m < behind || (m == ahead && m == behind)) continue;  // not a ridge maximum
      // Parabola through the logarithms: exact for a Gaussian ridge (a blurred step's gradient
      // profile), where a parabola through the magnitudes errs by up to ~0.05 px.
      if (ahead <= 0 || behind <= 0) continue;
      const double la = std::log(ahead), lm = std::log(m), lb = std::log(behind);
      const double curvature = lb - 2.0 * lm + la;
      double delta = curvature < 0 ? 0.5 * (lb - la) / curvature : 0.0;
      delta = std::clamp(delta, -0.5, 0.5);
      const Vec2 e = p + delta * n;
      if (!inAnnulus(e, 0.0)) continue;
      out.push_back({e, n, m});
    }
  return out;
}

// Inliers of the line (n, d) among the unused edgels: close to it and of the same polarity.
std::vector<int> inliersOf(const std::vector<Edgel>& es, const std::vector<bool>& used, const Vec2& n,
                           double d, const CornerEdgeOptions& o, double* score) {
  const double cos_tol = std::cos(o.orientation_tol_deg * kPi / 180.0);
  std::vector<int> in;
  double s = 0.0;
  for (size_t j = 0; j < es.size(); ++j) {
    if (used[j]) continue;
    if (std::abs(n.dot(es[j].p) - d) > o.inlier_px || n.dot(es[j].n) < cos_tol) continue;
    in.push_back(static_cast<int>(j));
    s += es[j].m;
  }
  if (score) *score = s;
  return in;
}

// Gradient-weighted total least squares line through the inliers, normal kept on n's side.
bool fitLine(const std::vector<Edgel>& es, const std::vector<int>& in, Vec2& n, double& d) {
  double w = 0.0;
  Vec2 mean = Vec2::Zero();
  for (int k : in) { mean += es[k].m * es[k].p; w += es[k].m; }
  if (w <= 0.0) return false;
  mean /= w;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k : in) {
    const Vec2 q = es[k].p - mean;
    cov += es[k].m * q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Vec2 normal = eig.eigenvectors().col(0);  // smallest eigenvalue: across the line
  if (normal.dot(n) < 0) normal = -normal;
  n = normal;
  d = n.dot(mean);
  return true;
}

double spanAlong(const std::vector<Edgel>& es, const std::vector<int>& in, const Vec2& n) {
  const Vec2 t(-n.y(), n.x());
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (int k : in) {
    lo = std::min(lo, t.dot(es[k].p));
    hi = std::max(hi, t.dot(es[k].p));
  }
  return in.empty() ? 0.0 : hi - lo;
}

double sinBetween(const Vec2& a, const Vec2& b) { return std::abs(a.x() * b.y() - a.y() * b.x()); }

// The strongest straight edge among the unused edgels that passes within max_line_offset_px of
// c and is not one of `found` (differs from each by >= 10 deg). Hypotheses: each edgel's own
// tangent; the best one's line is re-fitted to its inliers twice.
std::optional<Line> strongestLine(const std::vector<Edgel>& es, const std::vector<bool>& used, const Vec2& c,
                                  const CornerEdgeOptions& o, const std::vector<Line>& found) {
  const double min_distinct = std::sin(10.0 * kPi / 180.0);
  const auto admissible = [&](const Vec2& n, double d) {
    if (std::abs(n.dot(c) - d) > o.max_line_offset_px) return false;
    for (const auto& f : found)
      if (sinBetween(n, f.n) < min_distinct && std::abs(n.dot(c) - d - (f.n.dot(c) - f.d)) < o.inlier_px)
        return false;
    return true;
  };
  std::optional<Line> best;
  for (size_t i = 0; i < es.size(); ++i) {
    if (used[i]) continue;
    const Vec2 n = es[i].n;
    const double d = n.dot(es[i].p);
    if (!admissible(n, d)) continue;
    double score = 0.0;
    auto in = inliersOf(es, used, n, d, o, &score);
    if (static_cast<int>(in.size()) < o.min_edgels) continue;
    if (best && score <= best->score) continue;
    // Two re-fits: the hypothesis' normal is one noisy edgel's, the fitted one is the arm's.
    Line l{n, d, std::move(in), score};
    bool ok = true;
    for (int pass = 0; pass < 2 && ok; ++pass) {
      ok = fitLine(es, l.inliers, l.n, l.d);
      if (ok) l.inliers = inliersOf(es, used, l.n, l.d, o, &l.score);
    }
    if (!ok || static_cast<int>(l.inliers.size()) < o.min_edgels || !admissible(l.n, l.d)) continue;
    if (spanAlong(es, l.inliers, l.n) < o.min_span_px) continue;
    if (!best || l.score > best->score) best = std::move(l);
  }
  return best;
}

// Re-fits every line to its edgels that lie at least separation_px from every other line: near
// another edge the blurred gradient profiles overlap and bend the ridge. A line left with too
// few such edgels (or too short a span) is dropped.
std::vector<Line> separatedLines(const std::vector<Edgel>& es, std::vector<Line> lines, const CornerEdgeOptions& o) {
  const std::vector<bool> none(es.size(), false);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Line> next;
    for (size_t i = 0; i < lines.size(); ++i) {
      Line l = lines[i];
      std::vector<int> in;
      for (int k : inliersOf(es, none, l.n, l.d, o, nullptr)) {
        bool clear = true;
        for (size_t j = 0; j < lines.size() && clear; ++j)
          if (j != i && std::abs(lines[j].n.dot(es[k].p) - lines[j].d) < o.separation_px) clear = false;
        if (clear) in.push_back(k);
      }
      if (static_cast<int>(in.size()) < o.min_edgels || spanAlong(es, in, l.n) < o.min_span_px) continue;
      if (!fitLine(es, in, l.n, l.d)) continue;
      l.inliers = std::move(in);
      l.score = 0.0;
      for (int k : l.inliers) l.score += es[k].m;
      next.push_back(std::move(l));
    }
    lines = std::move(next);
  }
  return lines;
}

// Maximum-likelihood position of one line: the pixels of its strip (within strip_half_px across
// it, along the inliers' extent, at least separation_px from every other line) are fitted by a
// blurred step a + b * Phi((n . p - d) / s) (Gauss-Newton on angle, offset, a, b, s; Huber
// weights against clutter). Unlike the gradient ridge this uses every pixel's intensity and
// has no sampling bias. Returns false (line unchanged) when the fit is not sound.
// The inliers' extent along the line (tangent (-n.y, n.x)).
void extentOf(const std::vector<Edgel>& es, const Line& line, double& lo, double& hi) {
  const Vec2 t0(-line.n.y(), line.n.x());
  lo = std::numeric_limits<double>::max();
  hi = std::numeric_limits<double>::lowest();
  for (int k : line.inliers) {
    lo = std::min(lo, t0.dot(es[k].p));
    hi = std::max(hi, t0.dot(es[k].p));
  }
}

// Follows the edge of `line` beyond its inliers on the arm's side (away from the corner c), one
// pixel at a time, while a gradient ridge of its polarity stays within inlier_px of the line with
// at least arm_min_gradient_ratio of the inliers' mean magnitude (gaps of up to arm_max_gap_px
// allowed), up to arm_length_px from c. Moves the arm-side end of [lo, hi] to where it stops.
void traceArm(const Gradient& g, const Line& line, const std::vector<Edgel>& es, const Vec2& c,
              const CornerEdgeOptions& o, double& lo, double& hi) {
  if (line.inliers.empty()) return;
  const Vec2 t(-line.n.y(), line.n.x());
  double mean_m = 0.0, mean_t = 0.0;
  for (int k : line.inliers) { mean_m += es[k].m; mean_t += t.dot(es[k].p); }
  mean_m /= static_cast<double>(line.inliers.size());
  mean_t /= static_cast<double>(line.inliers.size());
  const double tc = t.dot(c);
  const double side = mean_t >= tc ? 1.0 : -1.0;
  const double ridge_min = std::max(o.min_gradient, o.arm_min_gradient_ratio * mean_m);
  const double cos_tol = std::cos(o.orientation_tol_deg * kPi / 180.0);
  double end = side > 0 ? hi : lo, last = end;
  for (int k = 1; std::abs(end + side * k - tc) <= o.arm_length_px; ++k) {
    const double s = end + side * k;
    const Vec2 foot = line.d * line.n + s * t;
    double best = -1.0, best_delta = 0.0;
    for (double delta = -o.inlier_px; delta <= o.inlier_px + 1e-9; delta += 0.125) {
      const double m = g.magAt(foot.x() + delta * line.n.x(), foot.y() + delta * line.n.y());
      if (m > best) { best = m; best_delta = delta; }
    }
    if (best < 0) break;  // the gradient patch ends here
    bool ok = best >= ridge_min;
    if (ok) {
      const Vec2 q = foot + best_delta * line.n;
      const int i = static_cast<int>(std::lround(q.x())) - g.origin.x, j = static_cast<int>(std::lround(q.y())) - g.origin.y;
      const Vec2 gr(g.gx.at<float>(j, i), g.gy.at<float>(j, i));
      ok = gr.norm() > 0 && line.n.dot(gr) / gr.norm() >= cos_tol;
    }
    if (ok) last = s;
    else if (std::abs(s - last) > o.arm_max_gap_px) break;
  }
  (side > 0 ? hi : lo) = last;
}

bool fitStepModel(const cv::Mat& grey, Line& line, const std::vector<Edgel>& es, const std::vector<Line>& others,
                  const CornerEdgeOptions& o, double lo, double hi) {
  const Vec2 t0(-line.n.y(), line.n.x());
  Vec2 p0 = Vec2::Zero();
  for (int k : line.inliers) p0 += es[k].p;
  if (line.inliers.empty()) return false;
  p0 /= static_cast<double>(line.inliers.size());
  p0 -= (line.n.dot(p0) - line.d) * line.n;  // on the line
  const double w = o.strip_half_px;
  std::vector<Vec2> px;
  std::vector<double> val;
  // The strip's bounding box (its four corners, one pixel of margin).
  double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
  for (const double along : {lo - 0.5, hi + 0.5})
    for (const double across : {-w, w}) {
      const Vec2 q = p0 + (along - t0.dot(p0)) * t0 + across * line.n;
      bx0 = std::min(bx0, q.x()); bx1 = std::max(bx1, q.x());
      by0 = std::min(by0, q.y()); by1 = std::max(by1, q.y());
    }
  const int x0 = static_cast<int>(std::floor(bx0 - 1)), x1 = static_cast<int>(std::ceil(bx1 + 1));
  const int y0 = static_cast<int>(std::floor(by0 - 1)), y1 = static_cast<int>(std::ceil(by1 + 1));
  for (int y = std::max(0, y0); y <= std::min(grey.rows - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(grey.cols - 1, x1); ++x) {
      const Vec2 p(x, y);
      const double along = t0.dot(p);
      if (std::abs(line.n.dot(p) - line.d) > w || along < lo - 0.5 || along > hi + 0.5) continue;
      bool clear = true;
      for (const auto& other : others)
        if (std::abs(other.n.dot(p) - other.d) < o.separation_px) clear = false;
      if (!clear) continue;
      px.push_back(p - p0);
      val.push_back(grey.at<uchar>(y, x));
    }
  if (px.size() < 12) return false;
  // Parameters: angle change phi, offset e, a, b, s; u = (n(phi) . q - e) / s.
  const double phi0 = std::atan2(line.n.y(), line.n.x());
  double phi = phi0, e = 0.0, s = 0.9, a = 0.0, b = 0.0;
  {
    double sa = 0, na = 0, sb = 0, nb = 0;
    for (size_t i = 0; i < px.size(); ++i) {
      const double u = line.n.dot(px[i]);
      if (u < -1.5) { sa += val[i]; ++na; }
      if (u > 1.5) { sb += val[i]; ++nb; }
    }
    if (na < 3 || nb < 3) return false;
    a = sa / na;
    b = sb / nb - a;
  }
  // On a long arm the plateaus may drift along the edge (shading of the curved skin, a lamp's
  // fall-off): then a and b vary linearly along it (a1, b1 per 10 px), else they are constants.
  const bool drift = o.arm_length_px > o.outer_radius_px;
  double a1 = 0.0, b1 = 0.0;
  std::vector<double> tau(px.size());
  for (size_t i = 0; i < px.size(); ++i) tau[i] = t0.dot(px[i]) / 10.0;
  std::vector<double> r(px.size()), us(px.size()), Phis(px.size()), ar(px.size());
  for (int it = 0; it < 15; ++it) {
    const Vec2 n(std::cos(phi), std::sin(phi)), dn(-std::sin(phi), std::cos(phi));
    Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
    for (size_t i = 0; i < px.size(); ++i) {  // the model once per pixel (erfc dominates the cost)
      us[i] = (n.dot(px[i]) - e) / s;
      Phis[i] = 0.5 * std::erfc(-us[i] / std::sqrt(2.0));
      r[i] = val[i] - (a + a1 * tau[i] + (b + b1 * tau[i]) * Phis[i]);
    }
    for (size_t i = 0; i < r.size(); ++i) ar[i] = std::abs(r[i]);
    std::nth_element(ar.begin(), ar.begin() + static_cast<long>(ar.size() / 2), ar.end());
    const double k = std::max(2.0, 2.5 * 1.4826 * ar[ar.size() / 2]);
    for (size_t i = 0; i < px.size(); ++i) {
      const double u = us[i];
      const double Phi = Phis[i];
      const double phid = std::exp(-0.5 * u * u) / std::sqrt(2.0 * kPi);
      const double bb = b + b1 * tau[i];
      Eigen::Matrix<double, 7, 1> J;
      J << bb * phid * dn.dot(px[i]) / s, -bb * phid / s, 1.0, Phi, -bb * phid * u / s,
          drift ? tau[i] : 0.0, drift ? Phi * tau[i] : 0.0;
      const double wt = std::abs(r[i]) <= k ? 1.0 : k / std::abs(r[i]);
      // The lower triangle of wt J J^T, as Eigen's selfadjoint rankUpdate sums it (column j
      // += (wt J_j) J_j..6) without its generic per-column call (a quarter of this fit's time).
      for (int j = 0; j < 7; ++j) {
        const double wj = wt * J(j);
        for (int q = j; q < 7; ++q) H(q, j) += wj * J(q);
      }
      g += wt * J * r[i];
    }
    H.triangularView<Eigen::StrictlyUpper>() = H.transpose();
    if (!drift) H(5, 5) = H(6, 6) = 1.0;
    H.diagonal() *= 1.0 + 1e-3;
    const Eigen::Matrix<double, 7, 1> step = H.ldlt().solve(g);
    if (!step.allFinite()) return false;
    phi += step(0); e += step(1); a += step(2); b += step(3); s += step(4); a1 += step(5); b1 += step(6);
    if (s < 0.3 || s > 3.0 || std::abs(e) > 1.0 || std::abs(phi - phi0) > 0.2) return false;
    if (std::abs(step(1)) < 1e-4 && std::abs(step(0)) < 1e-5) break;
  }
  const Vec2 n(std::cos(phi), std::sin(phi));
  line.n = n;
  line.d = n.dot(p0) + e;
  return true;
}

}  // namespace

CornerEdgeResult refineCornerByEdges(const cv::Mat& grey, const Vec2& start, const CornerEdgeOptions& o) {
  CornerEdgeResult r;
  r.point = start;
  if (!o.enabled) return r;
  if (grey.type() != CV_8UC1 || !start.allFinite()) {
    r.status = CornerEdgeStatus::OutsideImage;
    return r;
  }
  const int half = static_cast<int>(std::ceil(o.outer_radius_px + o.max_shift_px)) + 3;
  // The arms' gradient patch (only when arms are traced; a corner too close to the image border
  // for it keeps the annulus' support).
  const int arm_half = static_cast<int>(std::ceil(std::max(o.arm_length_px, o.outer_radius_px) + o.max_shift_px)) + 3;
  const double min_sin = std::sin(o.min_angle_deg * kPi / 180.0);
  // The arms' gradient once for every iteration and line: centred on the start, grown by the
  // distance the iterations may move the corner (the same values where the per-iteration patch
  // reached: Sobel differs only in a patch's outermost pixels).
  std::optional<Gradient> arm_gradient;
  if (o.arm_length_px > o.outer_radius_px)
    arm_gradient = gradientAround(grey, start, arm_half + static_cast<int>(std::ceil(o.max_shift_px)) * std::max(1, o.iterations) + 1);
  Vec2 c = start;
  for (int it = 0; it < std::max(1, o.iterations); ++it) {
    const auto g = gradientAround(grey, c, half);
    if (!g) { r.status = CornerEdgeStatus::OutsideImage; r.point = start; return r; }
    const std::vector<Edgel> es = edgelsAround(*g, c, o);
    if (static_cast<int>(es.size()) < 2 * o.min_edgels) {
      r.status = CornerEdgeStatus::FewEdgels; r.point = start; return r;
    }
    // Up to three edges through the corner: two arms, and a crease or a third region's edge.
    std::vector<bool> used(es.size(), false);
    std::vector<Line> lines;
    for (int k = 0; k < 3; ++k) {
      auto l = strongestLine(es, used, c, o, lines);
      if (!l) break;
      for (int j : l->inliers) used[j] = true;
      lines.push_back(std::move(*l));
    }
    lines = separatedLines(es, std::move(lines), o);
    // The strongest line and the strongest one at a safe angle to it.
    std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) { return a.score > b.score; });
    const Line* first = lines.empty() ? nullptr : &lines[0];
    const Line* second = nullptr;
    for (size_t k = 1; k < lines.size() && !second; ++k)
      if (sinBetween(lines[k].n, first->n) >= min_sin) second = &lines[k];
    if (!second) {
      r.status = lines.size() >= 2 ? CornerEdgeStatus::NearParallel : CornerEdgeStatus::NoSecondLine;
      r.point = start;
      return r;
    }
    // Final line positions: the step model where its fit is sound, else the edgel fit.
    Line fitted[2] = {*first, *second};
    if (o.step_model)
      for (int k = 0; k < 2; ++k) {
        std::vector<Line> others;
        for (const auto& l : lines)
          if (&l != (k == 0 ? first : second)) others.push_back(l);
        double lo = 0.0, hi = 0.0;
        extentOf(es, fitted[k], lo, hi);
        if (o.arm_length_px > o.outer_radius_px) {
          if (arm_gradient) traceArm(*arm_gradient, fitted[k], es, c, o, lo, hi);
          else if (const auto ga = gradientAround(grey, c, arm_half)) traceArm(*ga, fitted[k], es, c, o, lo, hi);
        }
        fitStepModel(grey, fitted[k], es, others, o, lo, hi);
      }
    Eigen::Matrix2d A;
    A << fitted[0].n.transpose(), fitted[1].n.transpose();
    const Vec2 q = A.partialPivLu().solve(Vec2(fitted[0].d, fitted[1].d));
    if (!q.allFinite() || (q - start).norm() > o.max_shift_px) {
      r.status = CornerEdgeStatus::TooFar; r.point = start; return r;
    }
    // A corner's edges are rays that end at the vertex; an edge that runs on through the
    // intersection (a T-junction of the outline with a background edge) makes it no corner.
    for (const Line* l : {first, second}) {
      const Vec2 t(-l->n.y(), l->n.x());
      int before = 0, after = 0;
      for (int k : l->inliers) (t.dot(es[k].p - q) < 0 ? before : after)++;
      if (std::min(before, after) > o.max_through_fraction * (before + after)) {
        r.status = CornerEdgeStatus::ThroughLine; r.point = start; return r;
      }
    }
    r.angle_deg = std::asin(std::min(1.0, sinBetween(fitted[0].n, fitted[1].n))) * 180.0 / kPi;
    r.inliers[0] = static_cast<int>(first->inliers.size());
    r.inliers[1] = static_cast<int>(second->inliers.size());
    r.point = q;
    r.status = CornerEdgeStatus::Refined;
    c = q;
  }
  return r;
}

}  // namespace pm
