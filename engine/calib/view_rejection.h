#pragma once
// Which calibration views are outliers: a robust z-score on the per-view RMS residual.
// z_i = (rms_i - median) / (1.4826 * MAD); a view is rejected when z_i > max_robust_z AND
// rms_i > min_ratio_to_median * median AND rms_i > min_rms_px. The last two keep good views
// when the MAD is tiny (every view equally good): a view at 0.09 px among views at 0.035 px
// is not a blunder, and dropping it only loses geometry.

#include <string>
#include <vector>

namespace pm::calib {

struct ViewRejectionOptions {
  bool enabled = true;              // false = keep every view (`calibrate ... --no-reject`)
  double max_robust_z = 3.5;        // Iglewicz & Hoaglin's outlier cut for modified z-scores
  double min_ratio_to_median = 2.0; // a rejected view's RMS is at least this x the median
  double min_rms_px = 0.25;         // good corner localization is well below a quarter pixel
};

struct RejectedView {
  std::string source;
  std::string reason;
};

// Indices (into rms) of the views to reject, with a reason each ("rms 1.9 px, robust z 6.1").
std::vector<int> outlierViews(const std::vector<double>& rms, const ViewRejectionOptions& o,
                              std::vector<std::string>* reasons = nullptr);

}  // namespace pm::calib
