#pragma once
// The coarse-level validation gate of thesis Fig. 5.3 as used at (re-)initialization
// (5.4.3.1, 5.4.3.2): find a *winning pair* of matched MFs whose 2D distance, relative
// displacement and flow all agree with the reference topology, then validate every other match
// against the position the winning MF predicts (its match plus the reference displacement),
// correcting wrong matches and replenishing missing ones from that prediction.

#include <functional>
#include <string>
#include <vector>

#include "engine/tracking/events.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct GateResult {
  bool winner_found = false;
  int winner_i = -1, winner_j = -1;
  std::vector<Vec2> points;     // validated / corrected / replenished matches
  std::vector<bool> accepted;   // the original match was kept
};

// Predicts every MF's match from anchors (MF indices whose match is trusted) and describes the
// model in `model`; an empty result keeps the last prediction. The gate calls it with the winning
// pair first, then with the winners plus the matches the last prediction accepted, until that set
// stops changing. Without a predictor the thesis' translation is used (re-initialization).
using GatePredictor =
    std::function<std::vector<Vec2>(const std::vector<int>& anchors, std::string* model)>;

// reference: MF positions whose topology the matches must reproduce (the buffers' source).
// from: where each match started (flow = to - from). to/valid: the matches.
// When no winning pair exists the valid matches are returned unchanged, the others stay unset.
GateResult coarseGate(const std::vector<Vec2>& reference, const std::vector<Vec2>& from,
                      const std::vector<Vec2>& to, const std::vector<bool>& valid,
                      const CoarseGateOptions& options, View view,
                      std::vector<SupervisionEvent>* events, const GatePredictor& predictor = {});

}  // namespace pm
