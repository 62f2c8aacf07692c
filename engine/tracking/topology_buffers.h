#pragma once
// Topological structure buffers (thesis 4.2.3): 2D distances and relative x/y displacements
// between every pair of MFs of one view.

#include <vector>

#include "engine/tracking/initialization_data.h"

namespace pm {

TopologyBuffers makeTopologyBuffers(const std::vector<Vec2>& mfs);

}  // namespace pm
