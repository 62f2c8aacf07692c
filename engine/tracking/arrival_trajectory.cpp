#include "engine/tracking/arrival_trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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
  // ArrivalTrajectoryOptions::per_mf_deformation: offset_i(t) = c_i + b t.
  bool per_mf = false;
  Vec2 b = Vec2::Zero();
  std::vector<Vec2> c;       // per MF
  std::vector<int> n;        // per MF: inlier observations (0: c_i from the consensus projections)
  std::vector<double> t_mean;  // per MF: their mean time
  double sxx = 0.0, t_all = 0.0;  // sum of squared times about each MF's mean; mean time overall
  Vec2 offset(double t, size_t i, const Vec2& u) const {
    if (per_mf) return c[i] + b * t;
    return (Eigen::Vector4d(1.0, t, u.x(), u.y()).transpose() * p).transpose();
  }
  Vec2 velocity() const { return per_mf ? b : Vec2(p.row(1).transpose()); }
  double velocitySe() const { return per_mf ? sigma / std::sqrt(sxx) : sigma * std::sqrt(std::max(0.0, cov(1, 1))); }
  // Standard error of the predicted offset of MF i at t (least-squares prediction error).
  double offsetSe(double t, size_t i, const Vec2& u) const {
    if (per_mf) {
      const double dt = n[i] > 0 ? t - t_mean[i] : t - t_all;
      return sigma * std::sqrt((n[i] > 0 ? 1.0 / n[i] : 1.0) + dt * dt / sxx);
    }
    const Eigen::Vector4d x(1.0, t, u.x(), u.y());
    return sigma * std::sqrt(std::max(0.0, double(x.transpose() * cov * x)));
  }
};

struct MfObservation {
  double t;  // relative to the latest frame
  size_t mf;
  Vec2 d;
};

// The per-MF deformation model (ArrivalTrajectoryOptions::per_mf_deformation): a fixed-effects
// least squares, b from each MF's own offset changes, c_i its mean offset less b t; outliers beyond
// outlier_sigmas robust sigmas dropped until stable. An MF with fewer than two inliers takes the
// consensus projection of the best-seen frame (most consensus MFs, the latest of equals),
// predicted[k][i] - b t_k: one observation has no redundancy, and a background match that joined
// one frame's consensus (v-fender-angle-20 frame 8: CamL's MF 5 at its init place, 18 px from its
// truth) then set that MF's whole trajectory.
// The robust residual scale of the inliers' residuals `rin` (non-empty), at least min_sigma_px:
// for isotropic 2D Gaussian residuals the median norm is sigma * sqrt(2 ln 2); then the inliers
// are the residuals `r` within outlier_sigmas of it. Returns whether the inlier set changed.
bool updateInliers(const std::vector<double>& r, std::vector<double> rin, const ArrivalTrajectoryOptions& o,
                   double* sigma, std::vector<char>* in) {
  std::nth_element(rin.begin(), rin.begin() + long(rin.size() / 2), rin.end());
  *sigma = std::max(o.min_sigma_px, rin[rin.size() / 2] / std::sqrt(2.0 * std::log(2.0)));
  bool changed = false;
  for (size_t k = 0; k < r.size(); ++k) {
    const char keep = r[k] <= o.outlier_sigmas * *sigma;
    changed = changed || keep != (*in)[k];
    (*in)[k] = keep;
  }
  return changed;
}

ViewFit fitViewPerMf(const std::vector<MfObservation>& obs, size_t mfs, const std::vector<double>& frame_t,
                     const std::vector<const std::vector<Vec2>*>& predicted, const std::vector<int>& frame_inliers,
                     const ArrivalTrajectoryOptions& o) {
  ViewFit f;
  f.per_mf = true;
  if (obs.size() < 4) return f;
  std::vector<char> in(obs.size(), 1);
  std::vector<Vec2> sd(mfs);
  std::vector<double> st(mfs);
  for (int iter = 0; iter < 8; ++iter) {
    f.n.assign(mfs, 0), f.t_mean.assign(mfs, 0.0), f.c.assign(mfs, Vec2::Zero());
    std::fill(sd.begin(), sd.end(), Vec2::Zero());
    std::fill(st.begin(), st.end(), 0.0);
    for (size_t k = 0; k < obs.size(); ++k)
      if (in[k]) ++f.n[obs[k].mf], st[obs[k].mf] += obs[k].t, sd[obs[k].mf] += obs[k].d;
    for (size_t i = 0; i < mfs; ++i)
      if (f.n[i] > 0) f.t_mean[i] = st[i] / f.n[i], sd[i] /= double(f.n[i]);
    double sxx = 0.0;
    Vec2 sxd = Vec2::Zero();
    for (size_t k = 0; k < obs.size(); ++k)
      if (in[k]) {
        const double dt = obs[k].t - f.t_mean[obs[k].mf];
        sxx += dt * dt, sxd += dt * (obs[k].d - sd[obs[k].mf]);
      }
    // No MF seen in two frames: no velocity.
    if (!(sxx > 1e-12)) return f;
    f.sxx = sxx;
    f.b = sxd / sxx;
    for (size_t i = 0; i < mfs; ++i)
      if (f.n[i] > 0) f.c[i] = sd[i] - f.b * f.t_mean[i];
    // Residuals; each scaled by sqrt(n / (n - 1)) for the MF's own mean fitted from them.
    std::vector<double> r(obs.size(), std::numeric_limits<double>::infinity()), rin;
    for (size_t k = 0; k < obs.size(); ++k) {
      const size_t i = obs[k].mf;
      if (f.n[i] == 0) continue;
      r[k] = (obs[k].d - f.c[i] - f.b * obs[k].t).norm();
      if (in[k] && f.n[i] >= 2) rin.push_back(r[k] * std::sqrt(double(f.n[i]) / (f.n[i] - 1)));
    }
    if (rin.empty()) return f;
    if (!updateInliers(r, std::move(rin), o, &f.sigma, &in)) break;
  }
  double t_sum = 0.0;
  int t_count = 0;
  for (size_t k = 0; k < obs.size(); ++k)
    if (in[k]) t_sum += obs[k].t, ++t_count;
  f.t_all = t_count > 0 ? t_sum / t_count : 0.0;
  long best = -1;
  for (size_t k = 0; k < predicted.size(); ++k)
    if (predicted[k] && predicted[k]->size() == mfs && (best < 0 || frame_inliers[k] >= frame_inliers[size_t(best)]))
      best = long(k);
  for (size_t i = 0; i < mfs; ++i) {
    if (f.n[i] >= 2) continue;
    if (best < 0) return f;  // no consensus projection: W(t) unknown
    f.c[i] = (*predicted[size_t(best)])[i] - f.b * frame_t[size_t(best)];
    f.n[i] = 0;  // its standard error: that of one frame's prediction
  }
  f.ok = f.b.norm() >= o.min_velocity_sigmas * f.velocitySe() && f.sigma <= o.consensus_inlier_px;
  return f;
}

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
    if (!updateInliers(r, std::move(rin), o, &f.sigma, &in)) break;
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
  std::vector<Vec2> predicted;  // the consensus motion's offset of every MF
  bool rigid = false;
  PatternPose pose;  // rigid only
};

// The rigid consensus from a seed (ArrivalTrajectoryOptions::rigid_consensus): the MFs within
// consensus_inlier_px of the rigid motion fitted to the seed, or, when fewer than
// consensus_min_mfs, to the seed less one MF (a seed may hold one MF matched to the background
// within consensus_seed_px); then refitted twice to those inliers.
struct RigidResult {
  PatternPose pose;
  std::vector<char> inliers;
  int count = 0;
};
RigidResult rigidFromSeed(const PatternView& pattern, const std::vector<Vec2>& d, const std::vector<int>& idx,
                          const std::vector<char>& seed, const Vec2& seed_a, const PatternPose* start,
                          const ArrivalTrajectoryOptions& o) {
  auto score = [&](const PatternPose& pose) {
    RigidResult r;
    r.pose = pose;
    r.inliers.assign(d.size(), 0);
    if (!pose.ok) return r;
    for (int i : idx)
      if ((d[size_t(i)] - pose.offsets[size_t(i)]).norm() <= o.consensus_inlier_px) r.inliers[size_t(i)] = 1, ++r.count;
    return r;
  };
  RigidResult best = score(fitPatternPose(pattern, d, seed, seed_a, start));
  const int seed_count = int(std::count(seed.begin(), seed.end(), 1));
  if (best.count < o.consensus_min_mfs && seed_count > 4)
    for (int j : idx) {
      if (!seed[size_t(j)]) continue;
      std::vector<char> less = seed;
      less[size_t(j)] = 0;
      RigidResult r = score(fitPatternPose(pattern, d, less, seed_a, start));
      if (r.count > best.count) best = std::move(r);
    }
  for (int round = 0; round < 2 && best.count >= o.consensus_min_mfs; ++round) {
    RigidResult r = score(fitPatternPose(pattern, d, best.inliers, seed_a, &best.pose));
    if (r.count < best.count) break;
    best = std::move(r);
  }
  return best;
}
Consensus consensus(const std::vector<Vec2>& u, const std::vector<Vec2>& d, const std::vector<char>& matched,
                    const ArrivalTrajectoryOptions& o, const PatternView& pattern, const PatternPose& previous) {
  const size_t n = std::min({u.size(), d.size(), matched.size()});
  std::vector<int> idx;
  for (size_t i = 0; i < n; ++i)
    if (matched[i]) idx.push_back(int(i));
  std::vector<char> best(matched.size(), 0);
  Eigen::Matrix2d best_A = Eigen::Matrix2d::Zero();
  Vec2 best_a = Vec2::Zero();
  int best_count = 0;
  double best_cost = 0.0;
  // The rigid consensus' seed: the affine sample most MFs agree with within consensus_seed_px.
  const bool rigid = o.rigid_consensus && pattern.points.size() == n && n > 0;
  std::vector<char> seed(matched.size(), 0);
  Vec2 seed_a = Vec2::Zero();
  int seed_count = 0;
  double seed_cost = 0.0;
  auto evaluate = [&](const Eigen::Matrix2d& A, const Vec2& a, bool affine_plausible) {
    std::vector<char> in(matched.size(), 0), loose(rigid ? matched.size() : 0, 0);
    int count = 0, loose_count = 0;
    double cost = 0.0, loose_cost = 0.0;
    for (int i : idx) {
      const double r = (d[size_t(i)] - a - A * u[size_t(i)]).norm();
      if (r <= o.consensus_inlier_px) in[size_t(i)] = 1, ++count, cost += r;
      if (rigid && r <= o.consensus_seed_px) loose[size_t(i)] = 1, ++loose_count, loose_cost += r;
    }
    if (affine_plausible && (count > best_count || (count == best_count && cost < best_cost)))
      best = in, best_count = count, best_cost = cost, best_A = A, best_a = a;
    if (rigid && (loose_count > seed_count || (loose_count == seed_count && loose_cost < seed_cost)))
      seed = std::move(loose), seed_count = loose_count, seed_cost = loose_cost, seed_a = a;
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
        // A rigid seed is judged by the rigid motion it leads to (rigid_max_rotation_deg): three
        // MFs on a curved panel turned 30 deg foreshorten beyond cos 30.
        const bool ok = plausible(A);
        if (ok || rigid) evaluate(A, d[p] - A * u[p], ok);
      }
  Consensus out;
  // Only a seed larger than the affine consensus can give more MFs (a straight arrival's affine
  // consensus already holds them: no rigid fit, the affine result unchanged).
  if (rigid && seed_count >= o.consensus_min_mfs && seed_count > best_count) {
    // From the init pose, and from the previous frame's rigid motion (the panel only translates
    // while it crosses the window).
    RigidResult r = rigidFromSeed(pattern, d, idx, seed, seed_a, nullptr, o);
    if (previous.ok && r.count < seed_count) {
      RigidResult q = rigidFromSeed(pattern, d, idx, seed, seed_a, &previous, o);
      if (q.count > r.count) r = std::move(q);
    }
    const PatternPose& pose = r.pose;
    const int count = r.count;
    const std::vector<char>& in = r.inliers;
    const bool plausible = pose.ok && pose.rotationDeg() <= o.rigid_max_rotation_deg &&
                           std::abs(pose.translation.z()) <= o.rigid_max_depth_shift_m;
    if (plausible && count >= o.consensus_min_mfs && count > best_count) {
      out.inliers = in;
      out.rigid = true;
      out.predicted = pose.offsets;
      out.pose = pose;
      out.worst_px = 0.0;
      for (const Vec2& p : pose.offsets) out.worst_px = std::max(out.worst_px, p.norm());
      return out;
    }
  }
  if (best_count < o.consensus_min_mfs) {
    out.inliers.assign(matched.size(), 0);
    return out;
  }
  out.inliers = best;
  out.worst_px = 0.0;
  for (const Vec2& ui : u) {
    out.predicted.push_back(best_a + best_A * ui);
    out.worst_px = std::max(out.worst_px, out.predicted.back().norm());
  }
  return out;
}

}  // namespace

ArrivalTrajectory::ArrivalTrajectory(std::vector<Vec2> init_left, std::vector<Vec2> init_right,
                                     ArrivalTrajectoryOptions options, PatternView pattern_left,
                                     PatternView pattern_right)
    : pattern_{std::move(pattern_left), std::move(pattern_right)}, options_(options) {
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
  const Consensus c[2] = {consensus(u_[0], offsets_left, matched_left, options_, pattern_[0], last_pose_[0]),
                          consensus(u_[1], offsets_right, matched_right, options_, pattern_[1], last_pose_[1])};
  for (int v = 0; v < 2; ++v)
    if (c[v].rigid) last_pose_[v] = c[v].pose;
  FrameConsensus out;
  for (int v = 0; v < 2; ++v) {
    f.matched[v] = c[v].inliers;
    f.predicted[v] = c[v].predicted;
    f.rigid[v] = out.rigid[v] = c[v].rigid;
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
    std::vector<MfObservation> mf_obs;
    std::vector<double> frame_t;
    std::vector<const std::vector<Vec2>*> predicted;
    std::vector<int> frame_inliers;
    bool rigid = false;
    for (const Frame& f : frames_) {
      rigid = rigid || f.rigid[v];
      frame_t.push_back(f.t - t0);
      frame_inliers.push_back(int(std::count(f.matched[v].begin(), f.matched[v].end(), 1)));
      predicted.push_back(f.predicted[v].size() == u[v].size() ? &f.predicted[v] : nullptr);
      for (size_t i = 0; i < f.offsets[v].size() && i < u[v].size(); ++i)
        if (i < f.matched[v].size() && f.matched[v][i]) {
          obs.push_back({Eigen::Vector4d(1.0, f.t - t0, u[v][i].x(), u[v][i].y()), f.offsets[v][i]});
          mf_obs.push_back({f.t - t0, i, f.offsets[v][i]});
          first_t = std::min(first_t, f.t);
        }
    }
    fit[v] = rigid && options_.per_mf_deformation ? fitViewPerMf(mf_obs, u[v].size(), frame_t, predicted, frame_inliers, options_)
                                                  : fitView(obs, options_);
    out.sigma_px[v] = fit[v].sigma;
    if (!fit[v].ok) return out;
    out.velocity_px_s[v] = fit[v].velocity();
    out.velocity_se_px_s[v] = fit[v].velocitySe();
  }
  out.span_s = t0 - first_t;
  // W(t) = max over views and MFs of |offset_i(t)|: convex, minimized between the smallest and the
  // largest of the per-MF minimizers (outside that range every term grows the same way).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int v = 0; v < 2; ++v) {
    const Vec2 b = fit[v].velocity();
    for (size_t i = 0; i < u[v].size(); ++i) {
      const double ti = -fit[v].offset(0.0, i, u[v][i]).dot(b) / b.squaredNorm();
      lo = std::min(lo, ti), hi = std::max(hi, ti);
    }
  }
  auto worst = [&](double t) {
    double w = 0.0;
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < u[v].size(); ++i) w = std::max(w, fit[v].offset(t, i, u[v][i]).norm());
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
      if (fit[v].offset(ts, i, u[v][i]).norm() > fit[v].offset(ts, k, u[v][k]).norm()) k = i;
    const double se = fit[v].offsetSe(ts, k, u[v][k]);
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
