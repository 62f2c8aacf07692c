// Acceptance on real images: the 13 stereo pairs shipped with Debian's opencv-doc package.
// OpenCV's stereo_calib sample reaches RMS 0.634 px and average epipolar error 0.445 px on them
// (issue 6); the sample's pipeline is re-run here too, so the comparison is made in one run on
// the same detections-from-scratch, measured the same way (sample_epipolar_error.h).

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/calib/opencv_conversions.h"
#include "engine/calib/sample_epipolar_error.h"
#include "engine/calib/stereo_calibration.h"

namespace pm::calib {
namespace {

const char* kData = "/usr/share/doc/opencv-doc/examples/data";

std::vector<std::string> files(const char* side) {
  std::vector<std::string> out;
  for (int i = 1; i <= 14; ++i) {
    if (i == 10) continue;  // not shipped
    char name[64];
    std::snprintf(name, sizeof name, "%s/%s%02d.jpg", kData, side, i);
    out.push_back(name);
  }
  return out;
}

bool haveData() { return std::filesystem::exists(std::string(kData) + "/left01.jpg"); }

// OpenCV 4.6 samples/cpp/stereo_calib.cpp, minus the GUI: its detection, its flags, its measure.
struct SampleFigures { double rms = 0, epipolar = 0; int pairs = 0; };
SampleFigures runOpenCvSample() {
  const cv::Size pattern(9, 6);
  std::vector<std::vector<cv::Point2f>> pts[2];
  cv::Size size;
  const auto L = files("left"), R = files("right");
  for (size_t i = 0; i < L.size(); ++i) {
    std::vector<cv::Point2f> c[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      cv::Mat img = cv::imread(k == 0 ? L[i] : R[i], cv::IMREAD_GRAYSCALE);
      size = img.size();
      bool found = false;
      for (int scale = 1; scale <= 2 && !found; ++scale) {
        cv::Mat timg = img;
        if (scale > 1) cv::resize(img, timg, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
        found = cv::findChessboardCorners(timg, pattern, c[k],
                                          cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (found && scale > 1) for (auto& p : c[k]) p *= 1.0f / float(scale);
      }
      ok = found;
      if (ok)
        cv::cornerSubPix(img, c[k], cv::Size(11, 11), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    }
    if (!ok) continue;
    pts[0].push_back(c[0]);
    pts[1].push_back(c[1]);
  }
  std::vector<cv::Point3f> model;
  for (int r = 0; r < 6; ++r) for (int c = 0; c < 9; ++c) model.emplace_back(float(c), float(r), 0.f);
  std::vector<std::vector<cv::Point3f>> obj(pts[0].size(), model);
  cv::Mat K[2], D[2], Rm, T, E, F;
  K[0] = cv::initCameraMatrix2D(obj, pts[0], size, 0);
  K[1] = cv::initCameraMatrix2D(obj, pts[1], size, 0);
  SampleFigures s;
  s.pairs = int(pts[0].size());
  s.rms = cv::stereoCalibrate(obj, pts[0], pts[1], K[0], D[0], K[1], D[1], size, Rm, T, E, F,
                              cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST +
                                  cv::CALIB_USE_INTRINSIC_GUESS + cv::CALIB_SAME_FOCAL_LENGTH +
                                  cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 +
                                  cv::CALIB_FIX_K5,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  StereoRig rig;  // the sample's camera 1 is its left image: here it plays CamR, which is fine
  rig.right = toCamera(K[0], D[0], size);   // for a symmetric measure
  rig.left = toCamera(K[1], D[1], size);
  rig.right_to_left = {toMat3(Rm), toVec3(T)};
  s.epipolar = sampleEpipolarError(rig, pts[1], pts[0]).mean_px;
  return s;
}

TEST(StereoRealData, BeatsOpenCvSampleOnAllThirteenPairs) {
  if (!haveData()) GTEST_SKIP() << "opencv-doc examples not installed";
  const BoardSpec board{9, 6, 0.025};
  auto pairs = detectPairs(files("left"), files("right"), board);
  ASSERT_TRUE(pairs.ok()) << pairs.message();
  EXPECT_EQ(pairs->left.size(), 13u);
  StereoCalibrationOptions all13;
  all13.intrinsics.rejection.enabled = false;
  all13.rejection.enabled = false;
  auto r = calibrateStereo(pairs->left, pairs->right, board, all13);
  ASSERT_TRUE(r.ok()) << r.message();
  const SampleFigures sample = runOpenCvSample();
  std::printf("ours: pairs %d rms %.4f (L %.4f R %.4f) epipolar %.4f baseline %.4f m\n",
              r->pairs_used, r->rms_stereo_px, r->rms_left_px, r->rms_right_px,
              r->epipolar_mean_px, r->rig.baseline());
  std::printf("sample re-run: pairs %d rms %.4f epipolar %.4f\n", sample.pairs, sample.rms,
              sample.epipolar);
  for (const auto& rej : r->rejected) std::printf("rejected %s: %s\n", rej.source.c_str(), rej.reason.c_str());
  // The figures for the sample, and the sample re-run here (same measure).
  EXPECT_EQ(r->pairs_used, 13);
  EXPECT_LT(r->rms_stereo_px, 0.634);
  EXPECT_LT(r->epipolar_mean_px, 0.445);
  EXPECT_LT(r->rms_stereo_px, sample.rms);
  EXPECT_LT(r->epipolar_mean_px, sample.epipolar);

  // With the default outlier-view rule, the rejected pairs are reported and the figures are
  // measured the same way on the pairs used.
  auto d = calibrateStereo(pairs->left, pairs->right, board);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->pairs_used + int(d->rejected.size()), 13);
  EXPECT_EQ(int(d->views.size()), d->pairs_used);
  for (const auto& rej : d->rejected) {
    std::printf("default rule rejected %s: %s\n", rej.source.c_str(), rej.reason.c_str());
    EXPECT_FALSE(rej.reason.empty());
  }
  std::printf("default rule: pairs %d rms %.4f epipolar %.4f\n", d->pairs_used, d->rms_stereo_px,
              d->epipolar_mean_px);
  EXPECT_LT(d->rms_stereo_px, 0.634);
  EXPECT_LT(d->epipolar_mean_px, 0.445);
  // The two runs agree on the rig (the square size is nominal, so compare in relative terms).
  EXPECT_NEAR(d->rig.baseline() / r->rig.baseline(), 1.0, 0.01);
}

}  // namespace
}  // namespace pm::calib
