#include "engine/geometry/normalization.h"

#include <string>

namespace pm {
namespace {

template <int D>
Expected<NormalizedPoints<D>> normalize(const Eigen::Matrix<double, D, Eigen::Dynamic>& x,
                                        const char* what) {
  if (x.cols() < 2)
    return makeError(std::string("normalization: ") + what + " needs at least 2 points, got " +
                     std::to_string(x.cols()));
  if (!x.allFinite())
    return makeError(std::string("normalization: ") + what + " contains NaN or infinite values");
  NormalizedPoints<D> out;
  out.centroid = x.rowwise().mean();
  const Eigen::Matrix<double, D, Eigen::Dynamic> c = x.colwise() - out.centroid;
  const double mean_distance = c.colwise().norm().mean();
  if (!(mean_distance > 0))
    return makeError(std::string("normalization: all points of the ") + what + " coincide");
  out.scale = kNormalizedMeanDistance / mean_distance;
  out.points = out.scale * c;
  return out;
}

}  // namespace

Expected<NormalizedPoints<3>> normalizeCloud(const Points3& cloud) {
  return normalize<3>(cloud, "3D cloud");
}

Expected<NormalizedPoints<2>> normalizePoints(const Points2& points) {
  return normalize<2>(points, "2D point set");
}

}  // namespace pm
