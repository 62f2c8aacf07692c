#pragma once
// 2D point error against truth for the estimator tests: RMS and max of the per-point distance.
// A lost (NaN) point makes both infinite, so a test can never pass by losing the points it
// checks (unlike axisErrors, which skips them).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/geometry/types.h"

namespace pm::test {

struct PointErrors {
  double rms = 0, max = 0;
};

inline PointErrors pointErrors(const std::vector<Vec2>& estimate, const std::vector<Vec2>& truth) {
  PointErrors e;
  if (estimate.empty()) return e;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const double d = (estimate[i] - truth[i]).norm();
    if (!std::isfinite(d)) return {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    e.rms += d * d;
    e.max = std::max(e.max, d);
  }
  e.rms = std::sqrt(e.rms / static_cast<double>(estimate.size()));
  return e;
}

}  // namespace pm::test
