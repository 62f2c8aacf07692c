#include "engine/tracking/fine_supervisor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/geometry/pose_refinement.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/tracking/stereo_measurement.h"
#include "engine/tracking/vnc_matcher.h"

namespace pm {
namespace {

double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

std::string num(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

Points3 columns(const Points3& p, const std::vector<int>& idx) {
  Points3 out(3, long(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) out.col(long(k)) = p.col(idx[k]);
  return out;
}

bool finite3(const Points3& p, long i) { return p.col(i).allFinite(); }

// Our addition (FineSupervisionOptions::image_space_fit): the drift test and the fit in the
// images, where LK measures. The pose comes from Arun on the measured MFs, refined on their
// CamL/CamR re-projection error; an MF is drifted when the fitted model misses it by more than
// image_drift_px in either view. With fit_one_view_mfs an MF measured in one view is fitted, and
// judged, on that view only (its other position is coarse supervision's extrapolation).
std::optional<RigidTransform> evaluateInImages(const StereoRig& rig, const FineReference& ref,
                                               const MfSet& set, const FineSupervisionOptions& o,
                                               FineOutcome& out, const PosePrior* prior) {
  const long n = ref.cloud.cols();
  const bool per_view = o.fit_measured_only && set.measured_left.size() == size_t(n) &&
                        set.measured_right.size() == size_t(n);
  // Per MF: the views whose position drives the fit and the drift test (bit 0 CamL, bit 1 CamR).
  std::vector<int> views(size_t(n), 3);
  std::vector<int> both, candidates;
  for (long i = 0; i < n; ++i) {
    if (!finite3(set.mf_3d, i)) continue;
    const int m = !per_view ? 3 : (set.measured_left[size_t(i)] ? 1 : 0) | (set.measured_right[size_t(i)] ? 2 : 0);
    if (m == 3) both.push_back(int(i));
    if (m == 3 || (o.fit_one_view_mfs && m != 0)) {
      candidates.push_back(int(i));
      views[size_t(i)] = m;
    }
  }
  // The cardinality test on view observations: the thesis' minimum, min_good_mfs MFs in both
  // views, is 2 min_good_mfs observations (12 residuals for the 6 pose parameters); 3 one-view
  // MFs would fix the pose exactly, with no redundancy to expose a wrong one.
  auto passes = [&](const std::vector<int>& mfs) {
    int observations = 0;
    for (int i : mfs) observations += (views[size_t(i)] & 1) + (views[size_t(i)] >> 1);
    return observations >= 2 * o.min_good_mfs && passesCardinalityAndCollinearity(ref, mfs, o);
  };
  // Arun's start from the MFs measured in both views (their triangulated points are measurements).
  std::vector<int> start = passesCardinalityAndCollinearity(ref, both, o) ? both : candidates;
  if (!passes(candidates)) {  // too few measured: use them all
    candidates.clear();
    views.assign(size_t(n), 3);
    for (long i = 0; i < n; ++i)
      if (finite3(set.mf_3d, i)) candidates.push_back(int(i));
    start = candidates;
  }
  if (candidates.size() < 3) return std::nullopt;
  auto arun = estimateRigidArun(columns(ref.cloud, start), columns(set.mf_3d, start));
  if (!arun) return std::nullopt;
  PoseRefinementOptions po;
  po.huber_px = o.image_drift_px;
  auto observations = [&](const std::vector<int>& mfs) {
    PoseObservations p;
    for (int i : mfs) {
      if (views[size_t(i)] & 1) p.left.push_back(i);
      if (views[size_t(i)] & 2) p.right.push_back(i);
    }
    return p;
  };
  auto refine = [&](const std::vector<int>& mfs, const RigidTransform& from) {
    return refinePoseByReprojection(rig, ref.cloud, set.mf_left, set.mf_right, observations(mfs), from, po, prior);
  };
  // The model's miss of MF i in the views that judge it.
  auto judged = [&](const PoseRefinement& r, long i) {
    const int m = views[size_t(i)];
    return std::max(m & 1 ? r.residual_left_px[size_t(i)] : 0.0, m & 2 ? r.residual_right_px[size_t(i)] : 0.0);
  };
  // Drifted = the fitted model misses the MF's position in either view by more than
  // image_drift_px (it is re-projected); returns the good MFs, judged on their measured views.
  auto classify = [&](const PoseRefinement& r) {
    out.residual = r.residual_px;
    std::vector<int> good;
    for (long i = 0; i < n; ++i) {
      out.drifted[size_t(i)] = !(out.residual[size_t(i)] <= o.image_drift_px);
      if (judged(r, i) <= o.image_drift_px) good.push_back(int(i));
    }
    return good;
  };
  // The final fit on `fit_on`, unless `from` was already refined on exactly those MFs.
  auto finalFit = [&](const std::vector<int>& fit_on, const PoseRefinement& from, const std::vector<int>& from_set) {
    const PoseRefinement r = fit_on == from_set ? from : refine(fit_on, from.reference_to_current);
    out.information = r.information;
    return r.reference_to_current;
  };
  const PoseRefinement all = refine(candidates, *arun);
  std::vector<int> good = classify(all);
  if (!passes(good) && o.consensus_fit) {
    // Our addition: several MFs wrong at once (a re-initialization under a moving occluder:
    // door-robot CamL MFs 0, 3, 4, 7 off by 13-19 px) pull the all-MF fit so far that no 3 MFs
    // agree with it, and the thesis' retry from the best MF inherits the same fit. Every
    // non-collinear triple of candidates is fitted instead (Arun, then the re-projection
    // refinement), and the triple that the most MFs agree with wins (RANSAC's consensus over
    // all minimal sets; 120 triples for 10 MFs).
    size_t best_count = 0;
    double best_sum = 0.0;
    PoseRefinement best;
    const size_t m = candidates.size();
    for (size_t a = 0; a < m; ++a)
      for (size_t b = a + 1; b < m; ++b)
        for (size_t c = b + 1; c < m; ++c) {
          const std::vector<int> triple = {candidates[a], candidates[b], candidates[c]};
          if (!passes(triple)) continue;
          auto t = estimateRigidArun(columns(ref.cloud, triple), columns(set.mf_3d, triple));
          if (!t) continue;
          PoseRefinement r = refine(triple, *t);
          size_t count = 0;
          double sum = 0.0;
          for (long i = 0; i < n; ++i)
            if (const double e = judged(r, i); e <= o.image_drift_px) ++count, sum += e;
          if (count > best_count || (count == best_count && count > 0 && sum < best_sum)) {
            best_count = count;
            best_sum = sum;
            best = std::move(r);
          }
        }
    if (best_count >= size_t(o.min_good_mfs)) {
      std::vector<int> inliers;
      for (long i = 0; i < n; ++i)
        if (judged(best, i) <= o.image_drift_px) inliers.push_back(int(i));
      const PoseRefinement refined = refine(inliers, best.reference_to_current);
      good = classify(refined);
      if (passes(good)) return finalFit(good, refined, inliers);
    }
  }
  if (!passes(good)) return std::nullopt;
  std::vector<bool> is_candidate(size_t(n), false);
  for (int i : candidates) is_candidate[size_t(i)] = true;
  std::vector<int> fit_on;
  for (int i : good)
    if (is_candidate[size_t(i)]) fit_on.push_back(i);
  if (!passes(fit_on)) fit_on = good;
  return finalFit(fit_on, all, candidates);
}

// One evaluation of steps 1-4; returns the fit when the good set passes.
std::optional<RigidTransform> evaluate(const StereoRig& rig, const FineReference& ref, const MfSet& set,
                                       const FineSupervisionOptions& o, FineOutcome& out, const PosePrior* prior) {
  ++out.passes;
  const long n = ref.cloud.cols();
  out.residual.assign(size_t(n), std::numeric_limits<double>::infinity());
  out.drifted.assign(size_t(n), true);
  out.information = Matrix6::Zero();
  if (o.image_space_fit) return evaluateInImages(rig, ref, set, o, out, prior);
  auto r = displacementResiduals(ref, set.mf_3d);
  if (!r) return std::nullopt;
  out.residual = *r;
  std::vector<int> good;
  for (long i = 0; i < n; ++i) {
    out.drifted[size_t(i)] = out.residual[size_t(i)] > o.drift_threshold;
    if (!out.drifted[size_t(i)]) good.push_back(int(i));
  }
  if (!passesCardinalityAndCollinearity(ref, good, o)) return std::nullopt;
  if (o.fit_measured_only && set.measured_left.size() == size_t(n) && set.measured_right.size() == size_t(n)) {
    std::vector<int> measured;  // Arun needs the triangulated point: measured in both views
    for (int i : good)
      if (set.measured_left[size_t(i)] && set.measured_right[size_t(i)]) measured.push_back(i);
    if (passesCardinalityAndCollinearity(ref, measured, o)) good = measured;
  }
  auto fit = estimateRigidArun(columns(ref.cloud, good), columns(set.mf_3d, good));
  if (!fit) return std::nullopt;
  return *fit;
}

void reproject(const StereoRig& rig, const FineReference& ref, const RigidTransform& fit,
               const std::vector<bool>& which, MfSet& set, std::vector<SupervisionEvent>& events,
               const std::vector<double>& residual) {
  for (size_t k = 0; k < which.size(); ++k) {
    if (!which[k]) continue;
    const Vec3 X = fit.apply(ref.cloud.col(long(k)));
    set.mf_3d.col(long(k)) = X;
    set.mf_left[k] = projectLeft(rig, X);
    set.mf_right[k] = projectRight(rig, X);
    const std::string d = "residual " + num("%.4f", residual[k]);
    events.push_back({"fine_reprojected", View::Left, int(k), d});
    events.push_back({"fine_reprojected", View::Right, int(k), d});
  }
}

int bestMf(const std::vector<double>& residual) {
  return int(std::min_element(residual.begin(), residual.end()) - residual.begin());
}

Vec2 relativeTo(const std::vector<Vec2>& mf, const TopologyBuffers& T, int best, int k) {
  return mf[size_t(best)] + Vec2(T.dx(best, k), T.dy(best, k));
}

}  // namespace

Expected<FineReference> makeFineReference(const Points3& cloud, const cv::Mat& image_left,
                                          const cv::Mat& image_right,
                                          const std::vector<Vec2>& mf_left,
                                          const std::vector<Vec2>& mf_right) {
  if (auto s = checkPointCloud(cloud, "reference MF cloud"); !s) return s.error();
  auto nrm = normalizeCloud(cloud);
  if (!nrm) return nrm.error();
  FineReference ref;
  ref.cloud = cloud;
  ref.normalized = *nrm;
  const Points3& p = ref.normalized.points;
  const long n = p.cols();
  ref.min_distance = ref.min_area = std::numeric_limits<double>::infinity();
  for (long i = 0; i < n; ++i)
    for (long j = i + 1; j < n; ++j) {
      ref.min_distance = std::min(ref.min_distance, (p.col(j) - p.col(i)).norm());
      for (long k = j + 1; k < n; ++k)
        ref.min_area = std::min(ref.min_area, triangleArea(p.col(i), p.col(j), p.col(k)));
    }
  ref.image_left = image_left;
  ref.image_right = image_right;
  ref.mf_left = mf_left;
  ref.mf_right = mf_right;
  return ref;
}

Expected<std::vector<double>> displacementResiduals(const FineReference& ref, const Points3& cloud) {
  if (cloud.cols() != ref.cloud.cols())
    return makeError("fine supervision: " + std::to_string(cloud.cols()) + " MFs, the reference has " +
                     std::to_string(ref.cloud.cols()));
  auto cur = normalizeCloud(cloud);
  if (!cur) return cur.error();
  // The rotation reference -> current (centred clouds, so it acts on S_N directly).
  auto rot = estimateRigidArun(ref.cloud, cloud);
  if (!rot) return rot.error();
  const Points3 derotated = rot->R.transpose() * cur->points;
  std::vector<double> r(size_t(cloud.cols()));
  for (long i = 0; i < cloud.cols(); ++i)
    r[size_t(i)] = (derotated.col(i) - ref.normalized.points.col(i)).cwiseAbs().sum();  // eq. 5.7
  return r;
}

bool passesCardinalityAndCollinearity(const FineReference& ref, const std::vector<int>& good,
                                      const FineSupervisionOptions& o) {
  if (int(good.size()) < o.min_good_mfs) return false;
  const Points3& p = ref.normalized.points;
  // The largest distance and triangle must exceed the bounds: the search stops at the first pair
  // and triple that do (all n^3 / 6 triples were 9880 area evaluations per call for 40 MFs).
  const double min_d = o.min_distance_factor * ref.min_distance, min_a = o.min_area_factor * ref.min_area;
  bool distance_ok = false;
  for (size_t a = 0; a < good.size() && !distance_ok; ++a)
    for (size_t b = a + 1; b < good.size() && !distance_ok; ++b)
      distance_ok = (p.col(good[b]) - p.col(good[a])).norm() > min_d;
  if (!distance_ok) return false;
  for (size_t a = 0; a < good.size(); ++a)
    for (size_t b = a + 1; b < good.size(); ++b)
      for (size_t c = b + 1; c < good.size(); ++c)
        if (triangleArea(p.col(good[a]), p.col(good[b]), p.col(good[c])) > min_a) return true;
  return false;
}

FineOutcome superviseFine(const StereoRig& rig, const Mat3& F, const FineReference& ref,
                          const TopologyBuffers& topology_left,
                          const TopologyBuffers& topology_right, const cv::Mat& current_left,
                          const cv::Mat& current_right, const TrackingOptions& options, MfSet& set,
                          std::vector<SupervisionEvent>& events, const PosePrior* prior) {
  const FineSupervisionOptions& o = options.fine;
  FineOutcome out;
  const size_t n = size_t(ref.cloud.cols());
  if (set.mf_left.size() != n || set.mf_right.size() != n || size_t(set.mf_3d.cols()) != n) {
    out.path = "skipped";
    return out;
  }
  auto remeasure = [&]() {
    StereoMeasurement m = measureStereo(rig, F, set.mf_left, set.mf_right,
                                        options.sampson_iterations, options.triangulation);
    set.mf_left = m.mf_left;
    set.mf_right = m.mf_right;
    set.mf_3d = m.mf_3d;
  };
  auto finish = [&](const RigidTransform& fit, const char* path) {
    std::vector<bool> which = out.drifted;
    if (o.reproject_all) which.assign(n, true);
    // An MF measured in one view only is re-projected too: its other position, and so its
    // triangulated point and the motion estimated from it, rest on an extrapolation.
    if (o.fit_one_view_mfs && set.measured_left.size() == n && set.measured_right.size() == n)
      for (size_t k = 0; k < n; ++k) which[k] = which[k] || set.measured_left[k] != set.measured_right[k];
    reproject(rig, ref, fit, which, set, events, out.residual);
    out.reference_to_current = fit;
    out.path = path;
  };

  if (auto fit = evaluate(rig, ref, set, o, out, prior)) {
    finish(*fit, "fit");
    return out;
  }
  int best = bestMf(out.residual);
  for (int attempt = 0; attempt < o.retries; ++attempt) {
    // Replenish every other MF from the best one with the buffers of relative displacements.
    events.push_back({"fine_replenished_from_best", View::Left, best,
                      "residual " + num("%.4f", out.residual[size_t(best)])});
    events.push_back({"fine_replenished_from_best", View::Right, best,
                      "residual " + num("%.4f", out.residual[size_t(best)])});
    const std::vector<Vec2> left0 = set.mf_left, right0 = set.mf_right;
    set.measured_left.clear();  // every MF but the best is now an extrapolation
    set.measured_right.clear();
    for (size_t k = 0; k < n; ++k) {
      if (int(k) == best) continue;
      set.mf_left[k] = relativeTo(left0, topology_left, best, int(k));
      set.mf_right[k] = relativeTo(right0, topology_right, best, int(k));
    }
    remeasure();
    if (auto fit = evaluate(rig, ref, set, o, out, prior)) {
      finish(*fit, "fit_after_replenish");
      return out;
    }
    best = bestMf(out.residual);
  }
  // Last resort: VNC against the reference frame, else the position relative to the best MF.
  const std::vector<Vec2> left0 = set.mf_left, right0 = set.mf_right;
  for (size_t k = 0; k < n; ++k) {
    if (!out.drifted[k] || int(k) == best) continue;
    for (int v = 0; v < 2; ++v) {
      const View view = View(v);
      const cv::Mat& ref_img = v == 0 ? ref.image_left : ref.image_right;
      const cv::Mat& cur_img = v == 0 ? current_left : current_right;
      const Vec2& ref_mf = v == 0 ? ref.mf_left[k] : ref.mf_right[k];
      std::vector<Vec2>& mf = v == 0 ? set.mf_left : set.mf_right;
      const VncMatch m = matchVnc(ref_img, ref_mf, cur_img, mf[k], options.vnc);
      if (m.found) {
        mf[k] = m.position;
        events.push_back({"fine_vnc", view, int(k),
                          "score " + num("%.3f", m.score) + ", hamming " +
                              std::to_string(m.hamming_before) + " -> " +
                              std::to_string(m.hamming_after)});
      } else {
        mf[k] = relativeTo(v == 0 ? left0 : right0, v == 0 ? topology_left : topology_right, best,
                           int(k));
        events.push_back({"fine_relative", view, int(k), "VNC score " + num("%.3f", m.score)});
      }
    }
  }
  remeasure();
  out.path = "vnc";
  return out;
}

}  // namespace pm
