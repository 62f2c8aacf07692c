#pragma once
// A supervision decision, recorded so that the GUI can draw it and the quality engineer can see
// why an MF moved (issue 5). Shared by set-up, re-initialization and tracking.

#include <string>

#include "engine/tracking/initialization_data.h"

namespace pm {

struct SupervisionEvent {
  std::string kind;    // e.g. "lk_rejected", "winning_pair", "replenished", "refined", ...
  View view = View::Left;
  int mf = -1;         // MF index in click order; -1 when the event concerns the whole view
  std::string detail;  // human-readable numbers (residual, distance, ...)
};

}  // namespace pm
