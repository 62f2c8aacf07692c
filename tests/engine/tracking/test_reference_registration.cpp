// Drift correction against the reference appearance (reference_registration.h, our addition to
// thesis 5.4.2.2). Synthetic corners for the registration itself; a door-clean render for the
// tracker: started from a pose that is off in depth and yaw (what door-all's occluded frames
// left behind: 15-30 mm of Z, a 2-3 deg turn, consistent across the MFs, so fine supervision
// accepts it), frame-to-frame LK carries the offset along, the correction removes it.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/reference_registration.h"
#include "engine/tracking/tracking_controller.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

// An L corner of the flange kind: skin `skin` grey, a 90 deg wedge of `wedge` grey with its
// vertex at `c` (sub-pixel, 8x supersampled), Gaussian blur 0.7 px (the simulator's).
cv::Mat cornerImage(const Vec2& c, double skin, double wedge) {
  const int s = 8;
  cv::Mat big(96 * s, 96 * s, CV_32F, cv::Scalar(skin));
  for (int y = 0; y < big.rows; ++y)
    for (int x = 0; x < big.cols; ++x) {
      const double px = (x + 0.5) / s - 0.5, py = (y + 0.5) / s - 0.5;
      if (px >= c.x() && py >= c.y()) big.at<float>(y, x) = float(wedge);
    }
  cv::Mat small, out;
  cv::resize(big, small, cv::Size(96, 96), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(small, small, cv::Size(0, 0), 0.7);
  small.convertTo(out, CV_8U);
  return out;
}

const ReferenceRegistrationOptions kOptions{};

// From 2.5 px off (a re-initialization's hidden MF placed by a wrong pose), under a 20 %
// brightness gain and +15 grey offset, the corner is found to the interpolation's accuracy.
TEST(ReferenceRegistration, FindsTheCornerFromOffUnderABrightnessChange) {
  const Vec2 ref_c(40.3, 41.7), cur_c(47.6, 44.2);
  const cv::Mat ref = cornerImage(ref_c, 120, 150);
  cv::Mat cur = cornerImage(cur_c, 120, 150);
  cur.convertTo(cur, CV_8U, 1.2, 15.0);
  const ReferenceMatch m = registerToReference(ref, ref_c, cur, cur_c + Vec2(2.0, -1.5),
                                               Eigen::Matrix2d::Identity(), kOptions);
  EXPECT_TRUE(m.accepted) << "zncc " << m.zncc;
  EXPECT_LT((m.position - cur_c).norm(), 0.1) << m.position.transpose();
  EXPECT_GT(m.zncc, 0.98);
}

// A flat occluder over half the window: the correlation drops below min_zncc and LK's position
// is kept (an occluder's edge must not pull the MF).
TEST(ReferenceRegistration, RejectsAnOccludedWindow) {
  const Vec2 c(40.0, 40.0);
  const cv::Mat ref = cornerImage(c, 120, 150);
  cv::Mat cur = cornerImage(c, 120, 150);
  cur(cv::Rect(41, 30, 20, 20)).setTo(60);
  const ReferenceMatch m = registerToReference(ref, c, cur, c + Vec2(0.5, 0.3), Eigen::Matrix2d::Identity(), kOptions);
  EXPECT_FALSE(m.accepted) << "zncc " << m.zncc << " at " << m.position.transpose();
}

// A match farther than max_shift_px from LK is not a refinement of LK's result.
TEST(ReferenceRegistration, RejectsAMatchBeyondTheShiftBound) {
  const Vec2 c(40.0, 40.0);
  const cv::Mat img = cornerImage(c, 120, 150);
  ReferenceRegistrationOptions o;
  o.max_shift_px = 1.0;
  const ReferenceMatch m = registerToReference(img, c, img, c + Vec2(2.0, 1.0), Eigen::Matrix2d::Identity(), o);
  EXPECT_FALSE(m.accepted);
}

TEST(ReferenceRegistration, FusionGainIsTheSteadyStateKalmanGain) {
  EXPECT_DOUBLE_EQ(referenceFusionGain(0.2, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(referenceFusionGain(0.0, 0.3), 0.0);
  // Equal sigmas: P = q (1 + sqrt 5) / 2, K = P / (P + q) = 0.618 (the golden ratio's inverse).
  EXPECT_NEAR(referenceFusionGain(0.2, 0.2), 0.5 * (std::sqrt(5.0) - 1.0), 1e-12);
  EXPECT_NEAR(referenceFusionGain(0.2, 0.3), 0.481, 1e-3);
}

TEST(ReferenceRegistration, PatternAffineRecoversScaleAndShear) {
  std::vector<Vec2> a = {{0, 0}, {100, 0}, {0, 80}, {100, 80}, {50, 30}}, b;
  Eigen::Matrix2d A;
  A << 1.05, 0.07, -0.04, 1.06;
  for (const Vec2& p : a) b.push_back(A * p + Vec2(12, -3));
  EXPECT_LT((patternAffine(a, b) - A).norm(), 1e-9);
}

struct DriftRun {
  bool ok = false;
  double first_z_mm = 0, last_z_mm = 0;  // MF 3D Z RMSE, first and last tracked frame
  double last_max_px = 0;                // worst MF 2D error, last frame
};

// Started at frame kStart from the true MFs of a pose moved kDepthMm away and turned kYawDeg
// about the panel's vertical axis through its centroid; tracked to the last frame.
constexpr int kStart = 6;
constexpr double kDepthMm = 20.0, kYawDeg = 2.0;

DriftRun trackFromOffsetPose(const Dataset& ds, const Truth& truth, const InitializationData& init,
                             const TrackingOptions& options) {
  DriftRun run;
  auto l0 = ds.loadFrame(kStart, View::Left), r0 = ds.loadFrame(kStart, View::Right);
  EXPECT_TRUE(l0.ok() && r0.ok());
  if (!l0 || !r0) return run;
  const TruthPose& p0 = truth.frames.at(size_t(kStart)).pose;
  const Vec3 c = p0.mf_3d.rowwise().mean();
  const Mat3 R = Eigen::AngleAxisd(kYawDeg * std::numbers::pi / 180.0, Vec3::UnitY()).toRotationMatrix();
  TrackingStart start{*l0, *r0, {}, {}, init.init_left, init.init_right, init.mf_left, init.mf_right, init.mf_3d};
  for (long i = 0; i < p0.mf_3d.cols(); ++i) {
    const Vec3 X = R * (p0.mf_3d.col(i) - c) + c + Vec3(0, 0, kDepthMm * 1e-3);
    start.mf_left.push_back(ds.sspme.left.project(ds.sspme.right_to_left.apply(X)));
    start.mf_right.push_back(ds.sspme.right.project(X));
  }
  auto ctl = TrackingController::create(ds.sspme, start, options);
  EXPECT_TRUE(ctl.ok()) << (ctl.ok() ? "" : ctl.message());
  if (!ctl) return run;
  for (int k = kStart + 1; k < ds.frameCount(); ++k) {
    auto l = ds.loadFrame(k, View::Left), r = ds.loadFrame(k, View::Right);
    EXPECT_TRUE(l.ok() && r.ok());
    if (!l || !r) return run;
    auto f = ctl->track(*l, *r);
    EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.message());
    if (!f) return run;
    const TruthPose& t = truth.frames.at(size_t(k)).pose;
    const double z = 1e3 * std::sqrt((f->mf_3d.row(2) - t.mf_3d.row(2)).squaredNorm() / double(t.mf_3d.cols()));
    double worst = 0;
    for (size_t i = 0; i < t.mf_left.size(); ++i)
      worst = std::max({worst, (f->mf_left[i] - t.mf_left[i]).norm(), (f->mf_right[i] - t.mf_right[i]).norm()});
    if (k == kStart + 1) run.first_z_mm = z;
    run.last_z_mm = z;
    run.last_max_px = worst;
    std::printf("  frame %d: Z RMSE %.1f mm, worst MF %.2f px\n", k, z, worst);
  }
  run.ok = true;
  return run;
}

// The acceptance bounds of issue 5 at the last frame: Z RMSE <= 10 mm, visible MFs <= 2.5 px.
// With the correction off (the thesis' frame-to-frame tracking) the start pose's offset stays:
// the same run must then break the Z bound, or the start does not test the correction.
TEST(ReferenceRegistrationSim, RemovesAPoseOffsetThatFrameToFrameLkKeeps) {
  if (std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "panelmark sim not available at " << test::panelmarkBinary();
  const std::string dir = test::renderSim("pm_refreg_sim", "door-clean", "door-clean", "", kStart + 5);
  ASSERT_FALSE(dir.empty()) << "panelmark sim failed";
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  const DriftRun with = trackFromOffsetPose(*ds, *truth, *init, TrackingOptions{});
  TrackingOptions off;
  off.reference.enabled = false;
  const DriftRun without = trackFromOffsetPose(*ds, *truth, *init, off);
  ASSERT_TRUE(with.ok && without.ok);
  std::printf("start %.0f mm / %.0f deg off: with the correction Z %.1f -> %.1f mm, last worst %.2f px; "
              "without Z %.1f -> %.1f mm, last worst %.2f px\n", kDepthMm, kYawDeg, with.first_z_mm,
              with.last_z_mm, with.last_max_px, without.first_z_mm, without.last_z_mm, without.last_max_px);
  EXPECT_LE(with.last_z_mm, 10.0);
  EXPECT_LE(with.last_max_px, 2.5);
  EXPECT_GT(without.last_z_mm, 10.0) << "frame-to-frame tracking lost the offset by itself: the start does not test the fix";
}

}  // namespace
}  // namespace pm
