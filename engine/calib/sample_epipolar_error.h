#pragma once
// The average epipolar error exactly as OpenCV's stereo_calib sample measures it (so that our
// figures compare with its 0.445 px): both point sets are undistorted with
// cv::undistortPoints(..., P = K), the epipolar lines of each set are computed in the other
// image with cv::computeCorrespondEpilines (normalized a^2 + b^2 = 1), and the error of a
// corner pair is |x_L . l_L| + |x_R . l_R| (the SUM of the two point-line distances); the
// result is the mean of that sum over all corner pairs.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/stereo_rig.h"

namespace pm::calib {

struct SampleEpipolarError {
  double mean_px = 0.0;             // the sample's "average epipolar err"
  std::vector<double> per_view_px;  // same measure per pair
};

SampleEpipolarError sampleEpipolarError(const StereoRig& rig,
                                        const std::vector<std::vector<cv::Point2f>>& left,
                                        const std::vector<std::vector<cv::Point2f>>& right);

}  // namespace pm::calib
