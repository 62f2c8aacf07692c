#pragma once
// Hartley-style normalization to the space S_N used by fine supervision (thesis 5.4.2.2):
// centroid at the origin and mean distance from it equal to sqrt(2).

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm {

inline constexpr double kNormalizedMeanDistance = 1.4142135623730951;  // sqrt(2)

template <int D>
struct NormalizedPoints {
  Eigen::Matrix<double, D, Eigen::Dynamic> points;  // normalized = scale * (x - centroid)
  Eigen::Matrix<double, D, 1> centroid;
  double scale = 1.0;
};

Expected<NormalizedPoints<3>> normalizeCloud(const Points3& cloud);
Expected<NormalizedPoints<2>> normalizePoints(const Points2& points);

}  // namespace pm
