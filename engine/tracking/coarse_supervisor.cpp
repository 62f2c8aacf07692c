#include "engine/tracking/coarse_supervisor.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace pm {
namespace {

std::string fmt(const char* f, double a, double b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

bool within(const Vec2& d, double tol) { return std::abs(d.x()) <= tol && std::abs(d.y()) <= tol; }

struct Winner {
  int i = -1, j = -1;
  int support = 0;
  double deviation = 0.0;
};

// Fig. 5.3: the three-fold gate on every pair of LK-accepted MFs.
std::optional<Winner> findWinningPair(const CoarseViewInput& in, const CoarseSupervisionOptions& o) {
  const int n = int(in.tracked.size());
  const TopologyBuffers& T = *in.topology;
  // Each MF's flow and LK flag once (the support count visits every MF for every passing pair).
  std::vector<Vec2> flow(static_cast<size_t>(n));
  std::vector<char> ok(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    flow[size_t(k)] = in.tracked[k] - in.previous[k];
    ok[size_t(k)] = in.ok[k];
  }
  std::optional<Winner> best;
  for (int i = 0; i < n; ++i) {
    if (!ok[size_t(i)]) continue;
    const Vec2 fi = flow[size_t(i)];
    for (int j = i + 1; j < n; ++j) {
      if (!ok[size_t(j)]) continue;
      const Vec2 d = in.tracked[j] - in.tracked[i];
      const double e1 = std::abs(d.norm() - T.distance(i, j));
      if (e1 > o.distance_tolerance_px) continue;                       // test 1
      const Vec2 e2(d.x() - T.dx(i, j), d.y() - T.dy(i, j));
      if (!within(e2, o.displacement_tolerance_px)) continue;           // test 2
      const Vec2 fj = flow[size_t(j)];
      if (!within(fi - fj, o.flow_tolerance_px)) continue;              // test 3
      Winner w{i, j, 0, e1 + e2.cwiseAbs().sum() + (fi - fj).cwiseAbs().sum()};
      if (!o.most_support) return w;  // the thesis: the first pair found wins
      const Vec2 f = 0.5 * (fi + fj);
      for (int k = 0; k < n; ++k)
        if (ok[size_t(k)] && within(flow[size_t(k)] - f, o.flow_tolerance_px)) ++w.support;
      if (!best || w.support > best->support ||
          (w.support == best->support && w.deviation < best->deviation))
        best = w;
    }
  }
  return best;
}

// Keeps an LK result only when it agrees with `expected` within the flow tolerance; otherwise the
// MF takes the expected position (corrected if LK had a result, replenished if LK lost it).
void applyExpected(View view, const CoarseViewInput& in, const std::vector<Vec2>& expected,
                   const std::vector<bool>& fixed, const CoarseSupervisionOptions& o,
                   CoarseViewOutcome& out, std::vector<SupervisionEvent>& events) {
  const int n = int(in.tracked.size());
  out.positions = in.tracked;
  out.measured = in.ok;
  for (int k = 0; k < n; ++k) {
    if (fixed[k]) continue;
    if (in.ok[k] && within(in.tracked[k] - expected[k], o.flow_tolerance_px)) continue;
    const Vec2 miss = in.tracked[k] - expected[k];
    out.positions[k] = expected[k];
    out.measured[k] = false;
    if (in.ok[k]) {
      ++out.corrected;
      events.push_back({"coarse_corrected", view, k, fmt("LK off by (%.2f, %.2f) px", miss.x(), miss.y())});
    } else {
      ++out.replenished;
      events.push_back({"coarse_replenished", view, k, "LK lost the MF"});
    }
  }
}

}  // namespace

TopologyBuffers buildTopologyBuffers(const std::vector<Vec2>& mf) {
  const int n = int(mf.size());
  TopologyBuffers t;
  t.distance.resize(n, n);
  t.dx.resize(n, n);
  t.dy.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 d = mf[j] - mf[i];
      t.dx(i, j) = d.x();
      t.dy(i, j) = d.y();
      t.distance(i, j) = d.norm();
    }
  return t;
}

CoarseOutcome superviseCoarse(const CoarseViewInput& left, const CoarseViewInput& right,
                              const CoarseSupervisionOptions& options) {
  CoarseOutcome out;
  const CoarseViewInput* in[2] = {&left, &right};
  std::optional<Winner> win[2];
  for (int v = 0; v < 2; ++v) win[v] = findWinningPair(*in[v], options);

  for (int v = 0; v < 2; ++v) {
    const View view = View(v);
    const CoarseViewInput& I = *in[v];
    CoarseViewOutcome& O = out.view[v];
    const int n = int(I.tracked.size());
    std::vector<Vec2> expected(n);
    std::vector<bool> fixed(n, false);
    if (win[v]) {
      const Winner& w = *win[v];
      const TopologyBuffers& T = *I.topology;
      O.has_winner = true;
      O.winner_i = w.i;
      O.winner_j = w.j;
      O.support = w.support;
      O.winner_flow = 0.5 * ((I.tracked[w.i] - I.previous[w.i]) + (I.tracked[w.j] - I.previous[w.j]));
      out.events.push_back({"coarse_winner", view, w.i,
                            "pair " + std::to_string(w.i) + "-" + std::to_string(w.j) +
                                ", support " + std::to_string(w.support)});
      // Expected positions from the buffer of relative displacements, seen from both winners.
      for (int k = 0; k < n; ++k) {
        const Vec2 from_i = I.tracked[w.i] + Vec2(T.dx(w.i, k), T.dy(w.i, k));
        const Vec2 from_j = I.tracked[w.j] + Vec2(T.dx(w.j, k), T.dy(w.j, k));
        expected[k] = 0.5 * (from_i + from_j);
      }
      fixed[w.i] = fixed[w.j] = true;
    } else if (win[1 - v] && options.cross_view_extrapolation) {
      const Winner& w = *win[1 - v];
      const CoarseViewInput& other = *in[1 - v];
      O.cross_view = true;
      O.winner_flow = 0.5 * ((other.tracked[w.i] - other.previous[w.i]) +
                             (other.tracked[w.j] - other.previous[w.j]));
      out.events.push_back({"coarse_cross_view", view, -1,
                            fmt("flow (%.2f, %.2f) px from the other view", O.winner_flow.x(),
                                O.winner_flow.y())});
      for (int k = 0; k < n; ++k) expected[k] = I.previous[k] + O.winner_flow;
    } else if (options.previous_motion_fallback) {
      O.previous_motion = true;
      out.events.push_back({"coarse_previous_motion", view, -1,
                            I.predicted.size() == size_t(n) ? "no winning pair in either view"
                                                            : "no winning pair, no previous motion"});
      for (int k = 0; k < n; ++k)
        expected[k] = I.predicted.size() == size_t(n) ? I.predicted[k] : I.previous[k];
    } else {
      O.positions = I.tracked;
      O.measured = I.ok;
      for (int k = 0; k < n; ++k)
        if (!I.ok[k]) O.positions[k] = I.previous[k];
      continue;
    }
    applyExpected(view, I, expected, fixed, options, O, out.events);
  }
  return out;
}

}  // namespace pm
