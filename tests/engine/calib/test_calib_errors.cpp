// Bad input to the calibration controllers: clear errors naming the input, never a crash.
// Plus the small building blocks (outlier rule, coverage, file round trips).

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/calib/checkerboard.h"
#include "engine/calib/coverage.h"
#include "engine/calib/intrinsics_calibration.h"
#include "engine/calib/intrinsics_file.h"
#include "engine/calib/robot_calibration.h"
#include "engine/calib/robot_poses.h"
#include "engine/calib/view_rejection.h"
#include "engine/calib/wand_detection.h"
#include "engine/station/default_rigs.h"

namespace pm::calib {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("pm_calib_err_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(CalibErrors, NoCheckerboardNamesTheFile) {
  const fs::path d = tempDir("noboard");
  const std::string file = (d / "blank.png").string();
  cv::Mat img(480, 640, CV_8U, cv::Scalar(128));
  cv::circle(img, {320, 240}, 50, cv::Scalar(20), -1);
  ASSERT_TRUE(cv::imwrite(file, img));
  auto r = detectCheckerboardInFile(file, BoardSpec{9, 6, 0.025});
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.message(), file)) << r.message();
  EXPECT_TRUE(contains(r.message(), "no 9x6 checkerboard")) << r.message();
  auto missing = detectCheckerboardInFile((d / "absent.png").string(), BoardSpec{});
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(contains(missing.message(), "absent.png"));
  EXPECT_TRUE(contains(missing.message(), "cannot read"));
  fs::remove_all(d);
}

TEST(CalibErrors, BoardSpecParsing) {
  EXPECT_TRUE(parseBoardSpec("9x6", 0.025).ok());
  EXPECT_FALSE(parseBoardSpec("9by6", 0.025).ok());
  EXPECT_FALSE(parseBoardSpec("9x6x2", 0.025).ok());
  EXPECT_FALSE(parseBoardSpec("7x7", 0.025).ok());  // 90-degree ambiguous
  EXPECT_FALSE(parseBoardSpec("9x6", 0.0).ok());
  EXPECT_FALSE(parseBoardSpec("1x6", 0.025).ok());
}

TEST(CalibErrors, TooFewViewsIsAnError) {
  std::vector<BoardDetection> views(3);
  for (auto& v : views) {
    v.image_size = {640, 480};
    v.corners.assign(54, cv::Point2f(1, 1));
  }
  auto r = calibrateIntrinsics(views, BoardSpec{9, 6, 0.025});
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.message(), "too few checkerboard views: 3")) << r.message();
}

TEST(CalibErrors, WandFrameWithOneLedHidden) {
  cv::Mat img(480, 640, CV_8U, cv::Scalar(10));
  cv::circle(img, {100, 100}, 4, cv::Scalar(255), -1);
  auto one = detectWandBlobs(img, "frame_7_L.png");
  ASSERT_FALSE(one.ok());
  EXPECT_TRUE(contains(one.message(), "frame_7_L.png"));
  EXPECT_TRUE(contains(one.message(), "1 LED blob"));
  cv::circle(img, {300, 200}, 2, cv::Scalar(255), -1);
  auto two = detectWandBlobs(img, "frame_7_L.png");
  ASSERT_TRUE(two.ok()) << two.message();
  EXPECT_NEAR(two->large.x(), 100, 0.05);  // the larger blob is labelled "large"
  EXPECT_NEAR(two->small.x(), 300, 0.05);
}

TEST(CalibErrors, RobotPoseFileProblemsNameTheFile) {
  const fs::path d = tempDir("poses");
  const std::string f = (d / "poses.json").string();
  EXPECT_TRUE(contains(readRobotPoses(f).message(), "cannot open"));
  std::ofstream(f) << "{ not json";
  EXPECT_TRUE(contains(readRobotPoses(f).message(), "not valid JSON"));
  std::ofstream(f) << R"({"format":"panelmark-robot-poses","format_version":1,"poses":[{"index":0,"R":[1,0,0,0,1,0,0,0,2],"T":[0,0,0]}]})";
  auto bad = readRobotPoses(f);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.message(), "poses[0]")) << bad.message();
  EXPECT_TRUE(contains(bad.message(), "not a rotation")) << bad.message();

  RobotPoses poses;
  poses[0] = {Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix(), Vec3(0.1, 0.2, 0.3)};
  poses[2] = {Mat3::Identity(), Vec3(1, 2, 3)};
  ASSERT_TRUE(writeRobotPoses(poses, f).ok());
  auto back = readRobotPoses(f);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((back->at(0).R - poses[0].R).norm(), 0.0);  // doubles round-trip exactly
  EXPECT_EQ((back->at(2).t - poses[2].t).norm(), 0.0);

  // An observation without its pose: an error naming the pair, not a silent skip.
  std::vector<RobotPoseObservation> obs(3);
  for (int i = 0; i < 3; ++i) {
    obs[size_t(i)].index = i;
    obs[size_t(i)].left.source = "robot/00000" + std::to_string(i) + "_L.png";
    obs[size_t(i)].left.corners.assign(54, cv::Point2f(100, 100));
    obs[size_t(i)].right.corners.assign(54, cv::Point2f(90, 100));
  }
  RobotCalibrationOptions o;
  auto r = calibrateRobot(defaultSspmeRig(), obs, poses, BoardSpec{9, 6, 0.03}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.message(), "no pose for image pair 1")) << r.message();
  EXPECT_TRUE(contains(r.message(), "000001_L.png")) << r.message();
  fs::remove_all(d);
}

TEST(CalibErrors, CameraFileRoundTripAndErrors) {
  const fs::path d = tempDir("camera");
  const std::string f = (d / "cam.yml").string();
  const PinholeCamera c = defaultSspmeRig().left;
  ASSERT_TRUE(writeCameraFile(c, "left", f).ok());
  auto back = readCameraFile(f);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_LT((back->K - c.K).norm(), 1e-9);
  ASSERT_EQ(back->distortion.size(), c.distortion.size());
  for (size_t i = 0; i < c.distortion.size(); ++i) EXPECT_NEAR(back->distortion[i], c.distortion[i], 1e-15);
  EXPECT_TRUE(contains(readCameraFile((d / "none.yml").string()).message(), "no such file"));
  std::ofstream(f) << "%YAML:1.0\n---\nformat: something-else\n";
  EXPECT_TRUE(contains(readCameraFile(f).message(), "format"));
  fs::remove_all(d);
}

TEST(CalibBlocks, OutlierRuleRejectsBlundersOnly) {
  std::vector<std::string> why;
  const auto out = outlierViews({0.20, 0.22, 0.19, 0.21, 0.18, 0.95, 0.20}, {}, &why);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], 5);
  EXPECT_TRUE(contains(why[0], "0.950"));
  // Tiny absolute residuals are never blunders, however the spread looks.
  EXPECT_TRUE(outlierViews({0.03, 0.031, 0.029, 0.03, 0.09}, {}).empty());
  ViewRejectionOptions off;
  off.enabled = false;
  EXPECT_TRUE(outlierViews({0.2, 0.2, 0.2, 0.2, 5.0}, off).empty());
}

TEST(CalibBlocks, CoverageMeasuresTheImageArea) {
  const cv::Size size(640, 480);
  std::vector<cv::Point2f> full = {{0, 0}, {639, 0}, {639, 479}, {0, 479}};
  std::vector<cv::Point2f> quarter = {{0, 0}, {319, 0}, {319, 239}, {0, 239}};
  EXPECT_GT(imageCoverage({full}, size).hull_fraction, 0.98);
  const auto q = imageCoverage({quarter}, size);
  EXPECT_NEAR(q.hull_fraction, 0.25, 0.02);
  EXPECT_NEAR(q.cell_fraction, 4.0 / 48.0, 1e-9);  // the four corner points fall in 4 of 8x6 cells
}

}  // namespace
}  // namespace pm::calib
