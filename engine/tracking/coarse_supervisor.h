#pragma once
// Coarse-level supervision of LK, thesis 5.4.1 (Fig. 5.3). Per view, find a "winning pair" of
// MFs whose 2D distance, relative displacement and flow agree with the topology buffers and with
// each other within +-2 px; correct the MFs whose flow disagrees with it and replenish the lost
// ones from the buffers. With a winner in one view only, its flow is carried to the other view;
// with none, the positions predicted by the previous frame's motion are used.

#include <array>
#include <optional>
#include <vector>

#include "engine/tracking/events.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

// The buffers of 2D distances and relative displacements (thesis 4.2.3) of one view.
TopologyBuffers buildTopologyBuffers(const std::vector<Vec2>& mf);

struct CoarseViewInput {
  std::vector<Vec2> previous;  // MF positions in the previous frame (image pixels)
  std::vector<Vec2> tracked;   // LK result
  std::vector<bool> ok;        // LK converged and passed the residual gate
  const TopologyBuffers* topology = nullptr;  // of `previous` (re-populated every frame)
  // Where the previous inter-frame motion puts the MFs (the no-winner fallback); empty = none.
  std::vector<Vec2> predicted;
};

struct CoarseViewOutcome {
  std::vector<Vec2> positions;  // supervised MF positions
  std::vector<bool> measured;   // the LK result was kept (not corrected or replenished)
  bool has_winner = false;
  int winner_i = -1, winner_j = -1;
  Vec2 winner_flow = Vec2::Zero();
  int support = 0;              // MFs whose flow agrees with the winner's (winner included)
  bool cross_view = false;      // flow carried from the other view
  bool previous_motion = false; // positions from the previous motion
  int corrected = 0, replenished = 0;
};

struct CoarseOutcome {
  std::array<CoarseViewOutcome, 2> view;  // indexed by View
  std::vector<SupervisionEvent> events;
};

CoarseOutcome superviseCoarse(const CoarseViewInput& left, const CoarseViewInput& right,
                              const CoarseSupervisionOptions& options);

}  // namespace pm
