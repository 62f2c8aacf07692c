#pragma once
// Conversions between the engine's Eigen types and OpenCV's calibration matrices.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/camera.h"

namespace pm::calib {

cv::Mat cameraMatrix(const PinholeCamera& c);      // 3x3 CV_64F
cv::Mat distortionVector(const PinholeCamera& c);  // 1xN CV_64F (N >= 5)
PinholeCamera toCamera(const cv::Mat& K, const cv::Mat& dist, cv::Size size);
Mat3 toMat3(const cv::Mat& m);
Vec3 toVec3(const cv::Mat& m);
cv::Mat toCv(const Mat3& m);
cv::Mat toCv(const Vec3& v);
RigidTransform fromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec);
std::vector<cv::Point2f> toCvPoints(const Points2& p);
Points2 toPoints2(const std::vector<cv::Point2f>& p);
Points3 toPoints3(const std::vector<cv::Point3f>& p);

}  // namespace pm::calib
