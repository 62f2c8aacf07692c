#include "engine/calib/sample_epipolar_error.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "engine/calib/opencv_conversions.h"

namespace pm::calib {

SampleEpipolarError sampleEpipolarError(const StereoRig& rig,
                                        const std::vector<std::vector<cv::Point2f>>& left,
                                        const std::vector<std::vector<cv::Point2f>>& right) {
  SampleEpipolarError e;
  // Our F satisfies x_L^T F x_R = 0, OpenCV's x_2^T F x_1 = 0: CamR is "image 1", CamL "image 2".
  const cv::Mat F = toCv(rig.fundamental());
  const cv::Mat KL = cameraMatrix(rig.left), KR = cameraMatrix(rig.right);
  const cv::Mat dL = distortionVector(rig.left), dR = distortionVector(rig.right);
  double total = 0.0;
  long points = 0;
  for (size_t v = 0; v < left.size() && v < right.size(); ++v) {
    std::vector<cv::Point2f> uL, uR;
    cv::undistortPoints(left[v], uL, KL, dL, cv::noArray(), KL);
    cv::undistortPoints(right[v], uR, KR, dR, cv::noArray(), KR);
    std::vector<cv::Vec3f> linesInLeft, linesInRight;
    cv::computeCorrespondEpilines(uR, 1, F, linesInLeft);   // l_L = F x_R
    cv::computeCorrespondEpilines(uL, 2, F, linesInRight);  // l_R = F^T x_L
    double sum = 0.0;
    for (size_t j = 0; j < uL.size(); ++j) {
      sum += std::abs(uL[j].x * linesInLeft[j][0] + uL[j].y * linesInLeft[j][1] + linesInLeft[j][2]) +
             std::abs(uR[j].x * linesInRight[j][0] + uR[j].y * linesInRight[j][1] + linesInRight[j][2]);
    }
    e.per_view_px.push_back(uL.empty() ? 0.0 : sum / double(uL.size()));
    total += sum;
    points += long(uL.size());
  }
  e.mean_px = points ? total / double(points) : 0.0;
  return e;
}

}  // namespace pm::calib
