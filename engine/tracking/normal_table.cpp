#include "engine/tracking/normal_table.h"

namespace pm {

NormalTable::NormalTable() {
  const double inv_sqrt_2pi = 1.0 / std::sqrt(2.0 * M_PI);
  for (int k = 0; k < kNodes; ++k) {
    const double z = nodeZ(k);
    nodes_[static_cast<size_t>(k)] = {0.5 * std::erfc(-z / std::sqrt(2.0)), std::exp(-0.5 * z * z) * inv_sqrt_2pi};
  }
}

const NormalTable& NormalTable::instance() {
  static const NormalTable table;
  return table;
}

}  // namespace pm
