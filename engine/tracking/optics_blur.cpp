#include "engine/tracking/optics_blur.h"

#include <algorithm>
#include <cmath>

namespace pm {

std::optional<double> medianFittedBlur(const std::vector<double>& left, const std::vector<double>& right) {
  std::vector<double> s;
  for (const std::vector<double>* v : {&left, &right})
    for (double x : *v)
      if (std::isfinite(x)) s.push_back(x);
  if (s.empty()) return std::nullopt;
  std::sort(s.begin(), s.end());
  const size_t h = s.size() / 2;
  return s.size() % 2 ? s[h] : 0.5 * (s[h - 1] + s[h]);
}

}  // namespace pm
