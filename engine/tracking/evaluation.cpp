#include "engine/tracking/evaluation.h"

#include <cmath>
#include <map>
#include <string>

namespace pm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Accumulates columns, then scores them with axisErrors.
template <int D>
struct Columns {
  std::vector<Eigen::Matrix<double, D, 1>> est, tru;
  void add(const Eigen::Matrix<double, D, 1>& e, const Eigen::Matrix<double, D, 1>& t) {
    est.push_back(e);
    tru.push_back(t);
  }
  AxisErrors<D> errors() const {
    Eigen::Matrix<double, D, Eigen::Dynamic> a(D, long(est.size())), b(D, long(est.size()));
    for (size_t i = 0; i < est.size(); ++i) {
      a.col(long(i)) = est[i];
      b.col(long(i)) = tru[i];
    }
    return axisErrors<D>(a, b);
  }
};

bool hasMfs(const TrackFrameResult& f) { return !f.mf_left.empty(); }

}  // namespace

Expected<EvaluationReport> evaluateTrackResult(const TrackResult& result, const Truth& truth) {
  std::map<int, const TruthFrame*> by_index;
  for (const TruthFrame& t : truth.frames) by_index[t.index] = &t;
  EvaluationReport rep;
  rep.detected_frame = result.detected_frame;
  rep.mf_count = result.mf_count;
  rep.min_mf_count = result.mf_count;
  Columns<2> c2[2][2];  // [view][hidden]
  Columns<3> c3, ctrans, cT, ctransfer;
  Columns<2> cdrift;
  std::vector<Vec2> offset0[2];
  double rot_sq = 0.0;
  const TrackFrameResult* prev = nullptr;
  const TruthFrame* prev_truth = nullptr;
  for (const TrackFrameResult& f : result.frames) {
    auto it = by_index.find(f.index);
    if (!hasMfs(f) || it == by_index.end()) {
      prev = nullptr;
      continue;
    }
    const TruthFrame& t = *it->second;
    const size_t n = f.mf_left.size();
    if (t.pose.mf_left.size() != n || f.mf_right.size() != n || size_t(f.mf_3d.cols()) != n)
      return makeError("evaluation: frame " + std::to_string(f.index) + " has " + std::to_string(n) +
                       " MFs, the truth has " + std::to_string(t.pose.mf_left.size()));
    ++rep.frames_scored;
    int present = 0;
    double last_max = 0.0;
    const bool first = offset0[0].empty();
    for (size_t i = 0; i < n; ++i) {
      for (int v = 0; v < 2; ++v) {
        const Vec2& e = v == 0 ? f.mf_left[i] : f.mf_right[i];
        const Vec2& g = v == 0 ? t.pose.mf_left[i] : t.pose.mf_right[i];
        const auto& vis = v == 0 ? t.visible_left : t.visible_right;
        const bool hidden = i < vis.size() && !vis[i];
        c2[v][hidden].add(e, g);
        if (first) offset0[v].push_back(e - g);
        else if (i < offset0[v].size()) cdrift.add(e - g - offset0[v][i], Vec2::Zero());
        if (!hidden && e.allFinite()) last_max = std::max(last_max, (e - g).norm());
      }
      if (f.mf_left[i].allFinite() && f.mf_right[i].allFinite()) ++present;
      c3.add(f.mf_3d.col(long(i)), t.pose.mf_3d.col(long(i)));
    }
    rep.lost_mf_frames += int(n) - present;
    rep.min_mf_count = std::min(rep.min_mf_count, present);
    rep.last_frame_visible_max_px = last_max;
    // Motion of a tracked frame whose predecessor was scored too.
    if (f.state == kStateTracking && prev && prev_truth && prev->index + 1 == f.index) {
      const Vec3 c = prev_truth->pose.mf_3d.rowwise().mean();
      const RigidTransform& em = f.motion;
      const RigidTransform& tm = t.motion;
      if (f.motion_valid) {
        ctrans.add(em.apply(c) - c, tm.apply(c) - c);
        cT.add(em.t, tm.t);
        for (long i = 0; i < prev_truth->pose.mf_3d.cols(); ++i)
          ctransfer.add(em.apply(prev_truth->pose.mf_3d.col(i)), t.pose.mf_3d.col(i));
        rot_sq += std::pow(rotationAngle(em.R * tm.R.transpose()) * 180.0 / M_PI, 2);
      } else {
        ctrans.add(Vec3::Constant(kNaN), Vec3::Zero());
      }
      ++rep.motions_scored;
    }
    prev = &f;
    prev_truth = &t;
  }
  if (rep.frames_scored == 0)
    return makeError("evaluation: no frame of the result has MFs and a truth frame (result '" +
                     result.dataset + "', truth '" + truth.dir + "')");
  for (int v = 0; v < 2; ++v) {
    MfErrors2D& m = v == 0 ? rep.left : rep.right;
    m.visible = c2[v][0].errors();
    m.hidden = c2[v][1].errors();
  }
  Columns<2> all[2];
  for (int h = 0; h < 2; ++h)
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < c2[v][h].est.size(); ++i) all[h].add(c2[v][h].est[i], c2[v][h].tru[i]);
  rep.both.visible = all[0].errors();
  rep.both.hidden = all[1].errors();
  rep.mf_3d = c3.errors();
  rep.drift = cdrift.errors();
  rep.translation = ctrans.errors();
  rep.motion_T = cT.errors();
  rep.transfer = ctransfer.errors();
  const long valid = rep.motion_T.count;
  rep.rotation_rmse_deg = valid ? std::sqrt(rot_sq / double(valid)) : 0.0;
  return rep;
}

}  // namespace pm
