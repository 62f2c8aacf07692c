#pragma once
// How much of the image the calibration views covered: distortion is only constrained where
// corners were seen, so an installer needs to know which parts of the image are empty.

#include <vector>

#include <opencv2/core.hpp>

namespace pm::calib {

struct Coverage {
  double hull_fraction = 0.0;  // fraction of the image inside the union of the boards' hulls
  double cell_fraction = 0.0;  // fraction of grid cells holding at least one corner
  int grid_cols = 0;
  int grid_rows = 0;
};

Coverage imageCoverage(const std::vector<std::vector<cv::Point2f>>& views, cv::Size image,
                       int grid_cols = 8, int grid_rows = 6);

}  // namespace pm::calib
