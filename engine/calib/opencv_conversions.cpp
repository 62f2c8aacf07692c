#include "engine/calib/opencv_conversions.h"

#include <opencv2/calib3d.hpp>

namespace pm::calib {

cv::Mat toCv(const Mat3& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

cv::Mat toCv(const Vec3& v) { return (cv::Mat_<double>(3, 1) << v.x(), v.y(), v.z()); }

Mat3 toMat3(const cv::Mat& m_in) {
  cv::Mat m;
  m_in.convertTo(m, CV_64F);
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

Vec3 toVec3(const cv::Mat& m_in) {
  cv::Mat m;
  m_in.convertTo(m, CV_64F);
  m = m.reshape(1, 3);
  return {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
}

cv::Mat cameraMatrix(const PinholeCamera& c) { return toCv(c.K); }

cv::Mat distortionVector(const PinholeCamera& c) {
  const size_t n = std::max<size_t>(5, c.distortion.size());
  cv::Mat d = cv::Mat::zeros(1, int(n), CV_64F);
  for (size_t i = 0; i < c.distortion.size(); ++i) d.at<double>(int(i)) = c.distortion[i];
  return d;
}

PinholeCamera toCamera(const cv::Mat& K, const cv::Mat& dist_in, cv::Size size) {
  PinholeCamera c;
  c.width = size.width;
  c.height = size.height;
  c.K = toMat3(K);
  cv::Mat dist;
  dist_in.convertTo(dist, CV_64F);
  dist = dist.reshape(1, 1);
  for (int i = 0; i < int(dist.total()); ++i) c.distortion.push_back(dist.at<double>(i));
  // Trailing zeros beyond the 5-coefficient model say nothing; keep files short.
  while (c.distortion.size() > 5 && c.distortion.back() == 0.0) c.distortion.pop_back();
  return c;
}

RigidTransform fromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  return {toMat3(R), toVec3(tvec)};
}

std::vector<cv::Point2f> toCvPoints(const Points2& p) {
  std::vector<cv::Point2f> out;
  out.reserve(size_t(p.cols()));
  for (long i = 0; i < p.cols(); ++i) out.emplace_back(float(p(0, i)), float(p(1, i)));
  return out;
}

Points2 toPoints2(const std::vector<cv::Point2f>& p) {
  Points2 out(2, long(p.size()));
  for (size_t i = 0; i < p.size(); ++i) out.col(long(i)) << p[i].x, p[i].y;
  return out;
}

Points3 toPoints3(const std::vector<cv::Point3f>& p) {
  Points3 out(3, long(p.size()));
  for (size_t i = 0; i < p.size(); ++i) out.col(long(i)) << p[i].x, p[i].y, p[i].z;
  return out;
}

}  // namespace pm::calib
