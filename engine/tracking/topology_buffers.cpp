#include "engine/tracking/topology_buffers.h"

namespace pm {

TopologyBuffers makeTopologyBuffers(const std::vector<Vec2>& mfs) {
  const auto n = static_cast<Eigen::Index>(mfs.size());
  TopologyBuffers b{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n),
                    Eigen::MatrixXd::Zero(n, n)};
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const Vec2 d = mfs[j] - mfs[i];
      b.dx(i, j) = d.x();
      b.dy(i, j) = d.y();
      b.distance(i, j) = d.norm();
    }
  return b;
}

}  // namespace pm
