#include "engine/tracking/arrival_trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace pm {
namespace {

struct Observation {
  Eigen::Vector4d row;  // [1, t, u_x, u_y]: t relative to the latest frame, u = x_i - x_mean
  Vec2 d;               // measured offset, px
};

struct ViewFit {
  bool ok = false;
  Eigen::Matrix<double, 4, 2> p = Eigen::Matrix<double, 4, 2>::Zero();  // rows a, b, A^T (x, y columns)
  double sigma = 0.0;
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();  // (J^T J)^-1 of the inliers: sigma^2 * cov per axis
  Vec2 offset(double t, const Vec2& u) const { return (Eigen::Vector4d(1.0, t, u.x(), u.y()).transpose() * p).transpose(); }
  Vec2 velocity() const { return p.row(1).transpose(); }
};

// Least squares on [1, t, u] -> offset, dropping observations beyond outlier_sigmas robust sigmas
// and refitting until the inlier set is stable.
ViewFit fitView(const std::vector<Observation>& obs, const ArrivalTrajectoryOptions& o) {
  ViewFit f;
  if (obs.size() < 4) return f;
  std::vector<char> in(obs.size(), 1);
  Eigen::Matrix4d n;
  for (int iter = 0; iter < 8; ++iter) {
    n.setZero();
    Eigen::Matrix<double, 4, 2> rhs = Eigen::Matrix<double, 4, 2>::Zero();
    int used = 0;
    for (size_t k = 0; k < obs.size(); ++k)
      if (in[k]) {
        n += obs[k].row * obs[k].row.transpose();
        rhs += obs[k].row * obs[k].d.transpose();
        ++used;
      }
    if (used < 4) return f;
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(n);
    // Degenerate: one time only (no velocity) or the MFs on a line (no A).
    if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 1e-9 * ldlt.vectorD().maxCoeff()) return f;
    f.p = ldlt.solve(rhs);
    std::vector<double> r(obs.size()), rin;
    for (size_t k = 0; k < obs.size(); ++k) {
      r[k] = (obs[k].d - (obs[k].row.transpose() * f.p).transpose()).norm();
      if (in[k]) rin.push_back(r[k]);
    }
    std::nth_element(rin.begin(), rin.begin() + long(rin.size() / 2), rin.end());
    // For isotropic 2D Gaussian residuals the median norm is sigma * sqrt(2 ln 2).
    f.sigma = std::max(o.min_sigma_px, rin[rin.size() / 2] / std::sqrt(2.0 * std::log(2.0)));
    bool changed = false;
    for (size_t k = 0; k < obs.size(); ++k) {
      const char keep = r[k] <= o.outlier_sigmas * f.sigma;
      changed = changed || keep != in[k];
      in[k] = keep;
    }
    if (!changed) break;
  }
  // The velocity is measured when it exceeds min_velocity_sigmas standard errors
  // (sigma * sqrt((N^-1)_bb), the same for both axes).
  f.cov = n.inverse();
  const double se = f.sigma * std::sqrt(f.cov(1, 1));
  // A residual scale beyond the per-frame consensus tolerance means the frames disagree (a look-
  // alike consensus in some of them): not a trajectory.
  f.ok = f.velocity().norm() >= o.min_velocity_sigmas * se && f.sigma <= o.consensus_inlier_px;
  return f;
}

// Keeps the matched MFs that agree with the affine motion (d = a + A u) found by most 3-MF samples
// within consensus_inlier_px, with a plausible deformation; none when fewer than
// consensus_min_mfs agree.
struct Consensus {
  std::vector<char> inliers;
  double worst_px = -1.0;  // max over all MFs of |a + A u| (-1: no consensus)
};
Consensus consensus(const std::vector<Vec2>& u, const std::vector<Vec2>& d, const std::vector<char>& matched,
                    const ArrivalTrajectoryOptions& o) {
  const size_t n = std::min({u.size(), d.size(), matched.size()});
  std::vector<int> idx;
  for (size_t i = 0; i < n; ++i)
    if (matched[i]) idx.push_back(int(i));
  std::vector<char> best(matched.size(), 0);
  Eigen::Matrix2d best_A = Eigen::Matrix2d::Zero();
  Vec2 best_a = Vec2::Zero();
  int best_count = 0;
  double best_cost = 0.0;
  auto evaluate = [&](const Eigen::Matrix2d& A, const Vec2& a) {
    std::vector<char> in(matched.size(), 0);
    int count = 0;
    double cost = 0.0;
    for (int i : idx) {
      const double r = (d[size_t(i)] - a - A * u[size_t(i)]).norm();
      if (r <= o.consensus_inlier_px) in[size_t(i)] = 1, ++count, cost += r;
    }
    if (count > best_count || (count == best_count && cost < best_cost))
      best = in, best_count = count, best_cost = cost, best_A = A, best_a = a;
  };
  auto plausible = [&](const Eigen::Matrix2d& A) {
    const Eigen::JacobiSVD<Eigen::Matrix2d> svd(Eigen::Matrix2d::Identity() + A);
    const Vec2 s = svd.singularValues();
    return s.minCoeff() >= 1.0 / o.consensus_max_scale && s.maxCoeff() <= o.consensus_max_scale;
  };
  for (size_t i = 0; i < idx.size(); ++i)
    for (size_t j = i + 1; j < idx.size(); ++j)
      for (size_t k = j + 1; k < idx.size(); ++k) {
        const size_t p = size_t(idx[i]), q = size_t(idx[j]), r = size_t(idx[k]);
        Eigen::Matrix2d M, D;
        M << u[q] - u[p], u[r] - u[p];
        D << d[q] - d[p], d[r] - d[p];
        // A near-collinear sample does not determine A (its smaller side under 10 px).
        if (Eigen::JacobiSVD<Eigen::Matrix2d>(M).singularValues().minCoeff() < 10.0) continue;
        const Eigen::Matrix2d A = D * M.inverse();
        if (!plausible(A)) continue;
        evaluate(A, d[p] - A * u[p]);
      }
  Consensus out;
  if (best_count < o.consensus_min_mfs) {
    out.inliers.assign(matched.size(), 0);
    return out;
  }
  out.inliers = best;
  out.worst_px = 0.0;
  for (const Vec2& ui : u) out.worst_px = std::max(out.worst_px, (best_a + best_A * ui).norm());
  return out;
}

}  // namespace

ArrivalTrajectory::ArrivalTrajectory(std::vector<Vec2> init_left, std::vector<Vec2> init_right,
                                     ArrivalTrajectoryOptions options)
    : options_(options) {
  const std::vector<Vec2>* init[2] = {&init_left, &init_right};
  for (int v = 0; v < 2; ++v) {
    Vec2 mean = Vec2::Zero();
    for (const Vec2& x : *init[v]) mean += x;
    if (!init[v]->empty()) mean /= double(init[v]->size());
    for (const Vec2& x : *init[v]) u_[v].push_back(x - mean);
  }
}

FrameConsensus ArrivalTrajectory::add(double t, const std::vector<Vec2>& offsets_left,
                                      const std::vector<char>& matched_left, const std::vector<Vec2>& offsets_right,
                                      const std::vector<char>& matched_right) {
  Frame f;
  f.t = t;
  f.offsets[0] = offsets_left, f.offsets[1] = offsets_right;
  const Consensus c[2] = {consensus(u_[0], offsets_left, matched_left, options_),
                          consensus(u_[1], offsets_right, matched_right, options_)};
  FrameConsensus out;
  for (int v = 0; v < 2; ++v) {
    f.matched[v] = c[v].inliers;
    out.inliers[v] = int(std::count(c[v].inliers.begin(), c[v].inliers.end(), 1));
  }
  out.ok = c[0].worst_px >= 0.0 && c[1].worst_px >= 0.0;
  out.worst_px = out.ok ? std::max(c[0].worst_px, c[1].worst_px) : 0.0;
  frames_.push_back(std::move(f));
  if (options_.max_frames > 0 && int(frames_.size()) > options_.max_frames) frames_.erase(frames_.begin());
  return out;
}

ClosestApproach ArrivalTrajectory::predict(double t_now) const {
  ClosestApproach out;
  out.frames = frames();
  if (frames_.size() < 2) return out;
  const double t0 = frames_.back().t;
  ViewFit fit[2];
  const std::vector<Vec2>* u = u_;
  double first_t = t0;  // the earliest frame with an observation
  for (int v = 0; v < 2; ++v) {
    if (u[v].empty()) return out;
    std::vector<Observation> obs;
    for (const Frame& f : frames_)
      for (size_t i = 0; i < f.offsets[v].size() && i < u[v].size(); ++i)
        if (i < f.matched[v].size() && f.matched[v][i]) {
          obs.push_back({Eigen::Vector4d(1.0, f.t - t0, u[v][i].x(), u[v][i].y()), f.offsets[v][i]});
          first_t = std::min(first_t, f.t);
        }
    fit[v] = fitView(obs, options_);
    out.sigma_px[v] = fit[v].sigma;
    if (!fit[v].ok) return out;
    out.velocity_px_s[v] = fit[v].velocity();
    out.velocity_se_px_s[v] = fit[v].sigma * std::sqrt(std::max(0.0, fit[v].cov(1, 1)));
  }
  out.span_s = t0 - first_t;
  // W(t) = max over views and MFs of |offset_i(t)|: convex, minimized between the smallest and the
  // largest of the per-MF minimizers (outside that range every term grows the same way).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int v = 0; v < 2; ++v) {
    const Vec2 b = fit[v].velocity();
    for (const Vec2& ui : u[v]) {
      const double ti = -fit[v].offset(0.0, ui).dot(b) / b.squaredNorm();
      lo = std::min(lo, ti), hi = std::max(hi, ti);
    }
  }
  auto worst = [&](double t) {
    double w = 0.0;
    for (int v = 0; v < 2; ++v)
      for (const Vec2& ui : u[v]) w = std::max(w, fit[v].offset(t, ui).norm());
    return w;
  };
  // Golden-section search down to a microsecond.
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi, x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = worst(x1), f2 = worst(x2);
  for (int k = 0; k < 100 && b - a > 1e-6; ++k) {
    if (f1 <= f2) b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = worst(x1);
    else a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = worst(x2);
  }
  const double ts = 0.5 * (a + b);
  out.t = t0 + ts;
  out.worst_px = worst(ts);
  // The time's standard error: per view, the worst MF's predicted offset at t* is uncertain by
  // sigma * sqrt(x^T cov x) (least-squares prediction error) along a trajectory moving at |b|.
  for (int v = 0; v < 2; ++v) {
    size_t k = 0;
    for (size_t i = 1; i < u[v].size(); ++i)
      if (fit[v].offset(ts, u[v][i]).norm() > fit[v].offset(ts, u[v][k]).norm()) k = i;
    const Eigen::Vector4d x(1.0, ts, u[v][k].x(), u[v][k].y());
    const double se = fit[v].sigma * std::sqrt(std::max(0.0, double(x.transpose() * fit[v].cov * x)));
    out.t_sigma = std::max(out.t_sigma, se / fit[v].velocity().norm());
  }
  out.now_px = worst(t_now - t0);
  out.valid = true;
  return out;
}

bool atClosestApproach(const ClosestApproach& a, double t, double period, const ArrivalTrajectoryOptions& o) {
  if (!a.valid || !(period > 0.0) || a.t > t + 0.5 * period) return false;
  return a.t_sigma <= o.max_sigma_periods * period || a.t + o.passed_sigmas * a.t_sigma <= t;
}

}  // namespace pm
