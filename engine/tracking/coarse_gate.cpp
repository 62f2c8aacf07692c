#include "engine/tracking/coarse_gate.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "engine/tracking/topology_buffers.h"

namespace pm {

GateResult coarseGate(const std::vector<Vec2>& reference, const std::vector<Vec2>& from,
                      const std::vector<Vec2>& to, const std::vector<bool>& valid,
                      const CoarseGateOptions& o, View view,
                      std::vector<SupervisionEvent>* events, const GatePredictor& predictor) {
  const int n = static_cast<int>(reference.size());
  GateResult r;
  r.points = to;
  r.accepted = valid;
  const TopologyBuffers b = makeTopologyBuffers(reference);
  auto emit = [&](const char* kind, int mf, const std::string& detail) {
    if (events) events->push_back({kind, view, mf, detail});
  };
  // The three tests of Fig. 5.3. Among the pairs that pass, the one with the smallest summed
  // normalized deviation wins (the thesis stops at the first; for 6-12 MFs trying all 66 pairs
  // is cheap and prefers the most consistent one).
  double best = std::numeric_limits<double>::max();
  for (int i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (!valid[j]) continue;
      const Vec2 d = to[j] - to[i];
      const double e_dist = std::abs(d.norm() - b.distance(i, j));
      if (e_dist > o.distance_tol_px) continue;
      const double e_rel = std::max(std::abs(d.x() - b.dx(i, j)), std::abs(d.y() - b.dy(i, j)));
      if (e_rel > o.relative_tol_px) continue;
      const Vec2 f = (to[j] - from[j]) - (to[i] - from[i]);
      const double e_flow = f.cwiseAbs().maxCoeff();
      if (e_flow > o.flow_tol_px) continue;
      const double score = e_dist / o.distance_tol_px + e_rel / o.relative_tol_px + e_flow / o.flow_tol_px;
      if (score < best) {
        best = score;
        r.winner_found = true;
        r.winner_i = i;
        r.winner_j = j;
      }
    }
  }
  if (!r.winner_found) {
    emit("no_winning_pair", -1, "");
    return r;
  }
  // Prediction of every MF from the two winners (their mean, so one winner's LK error is halved).
  std::vector<Vec2> pred(n);
  for (int k = 0; k < n; ++k)
    pred[k] = 0.5 * (to[r.winner_i] + reference[k] - reference[r.winner_i]) +
              0.5 * (to[r.winner_j] + reference[k] - reference[r.winner_j]);
  std::string model = "translation";
  auto within = [&](int k) { return valid[k] && (to[k] - pred[k]).cwiseAbs().maxCoeff() <= o.accept_radius_px; };
  if (predictor) {
    // From the winning pair, then from the winners plus the matches the last prediction
    // accepted, until that set stops changing (at most once per MF).
    std::vector<int> anchors{r.winner_i, r.winner_j};
    for (int pass = 0; pass < n; ++pass) {
      std::string m;
      auto p = predictor(anchors, &m);
      if (static_cast<int>(p.size()) != n) break;
      pred = std::move(p);
      model = m;
      std::vector<int> next{r.winner_i, r.winner_j};
      for (int k = 0; k < n; ++k)
        if (k != r.winner_i && k != r.winner_j && within(k)) next.push_back(k);
      if (next == anchors) break;
      anchors = std::move(next);
    }
  }
  {
    std::ostringstream s;
    s << "pair (" << r.winner_i << ", " << r.winner_j << "); prediction: " << model;
    emit("winning_pair", r.winner_i, s.str());
  }
  for (int k = 0; k < n; ++k) {
    if (k == r.winner_i || k == r.winner_j) continue;
    if (within(k)) continue;
    std::ostringstream s;
    s.precision(6);
    if (valid[k]) {
      s << "match (" << to[k].x() << ", " << to[k].y() << ") " << std::setprecision(3) << (to[k] - pred[k]).norm()
        << " px from the winning pair's prediction (" << std::setprecision(6) << pred[k].x() << ", " << pred[k].y()
        << ")";
      emit("corrected", k, s.str());
    } else {
      emit("replenished", k, "no valid match");
    }
    r.points[k] = pred[k];
    r.accepted[k] = false;
  }
  return r;
}

}  // namespace pm
