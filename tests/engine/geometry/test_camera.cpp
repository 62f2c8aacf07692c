#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "engine/geometry/camera.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

TEST(Camera, ProjectionMatchesOpenCV) {
  const PinholeCamera cam = defaultSspmeRig().left;
  std::vector<cv::Point3d> pts;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 50; ++i) pts.emplace_back(u(rng), u(rng) * 0.8, 3.1 + u(rng));
  cv::Matx33d K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K(r, c) = cam.K(r, c);
  std::vector<cv::Point2d> cvp;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cam.distortion, cvp);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec2 p = cam.project(Vec3(pts[i].x, pts[i].y, pts[i].z));
    EXPECT_NEAR(p.x(), cvp[i].x, 1e-9);
    EXPECT_NEAR(p.y(), cvp[i].y, 1e-9);
  }
}

TEST(Camera, UndistortInvertsDistortionAcrossTheImage) {
  const PinholeCamera cam = defaultSspmeRig().right;
  for (double x = 0; x < cam.width; x += 40)
    for (double y = 0; y < cam.height; y += 40) {
      const Vec2 ideal = cam.undistort(Vec2(x, y));
      const Vec3 ray = cam.K.inverse() * ideal.homogeneous();
      const Vec2 again = cam.project(ray);
      EXPECT_NEAR(again.x(), x, 1e-9);
      EXPECT_NEAR(again.y(), y, 1e-9);
    }
}

TEST(Camera, PointsBehindProjectToNaNAndContainsUsesOpenCVPixelCentres) {
  const PinholeCamera cam = defaultSspmeRig().right;
  EXPECT_FALSE(cam.project(Vec3(0, 0, -1)).allFinite());
  EXPECT_TRUE(cam.contains(Vec2(-0.49, 0)));
  EXPECT_FALSE(cam.contains(Vec2(-0.51, 0)));
  EXPECT_TRUE(cam.contains(Vec2(639.49, 479.49)));
  EXPECT_FALSE(cam.contains(Vec2(639.51, 10)));
}

}  // namespace
}  // namespace pm
