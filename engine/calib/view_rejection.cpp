#include "engine/calib/view_rejection.h"

#include <algorithm>
#include <cstdio>

namespace pm::calib {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(n), v.end());
  double m = v[n];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + long(n)));
  return m;
}

}  // namespace

std::vector<int> outlierViews(const std::vector<double>& rms, const ViewRejectionOptions& o,
                              std::vector<std::string>* reasons) {
  std::vector<int> out;
  if (!o.enabled || rms.size() < 4) return out;  // too few views for a robust spread
  const double med = median(rms);
  std::vector<double> dev;
  for (double r : rms) dev.push_back(std::abs(r - med));
  const double mad = std::max(1.4826 * median(dev), 1e-12);
  for (size_t i = 0; i < rms.size(); ++i) {
    const double z = (rms[i] - med) / mad;
    if (z > o.max_robust_z && rms[i] > o.min_ratio_to_median * med && rms[i] > o.min_rms_px) {
      out.push_back(int(i));
      if (reasons) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "outlier view: rms %.3f px vs median %.3f px (robust z %.1f > %.1f)", rms[i],
                      med, z, o.max_robust_z);
        reasons->push_back(buf);
      }
    }
  }
  return out;
}

}  // namespace pm::calib
