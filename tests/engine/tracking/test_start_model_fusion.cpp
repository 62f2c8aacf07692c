// The rigid model of fine supervision fused from the set-up cloud and the start frame
// (start_model_fusion.h, FineSupervisionOptions::start_fusion), and the start frame's windows for
// the reference registration (ReferenceRegistrationOptions::start_appearance). Synthetic clouds
// for the fusion rule; a door-rotated render for the tracker: a panel arriving turned 25 deg
// from the set-up pose must not be tracked worse than its start frame's measurements.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/station/default_rigs.h"
#include "engine/tracking/start_model_fusion.h"
#include "engine/tracking/stereo_measurement.h"
#include "engine/tracking/tracking_controller.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

// A door-sized MF pattern (0.9 x 0.5 m) at the rig's 3.1 m working distance, in CamR.
Points3 doorCloud() {
  Points3 p(3, 10);
  for (int i = 0; i < 10; ++i) p.col(i) = Vec3(-0.45 + 0.1 * i, (i % 2 ? -0.25 : 0.25) - 0.02 * i, 3.1 + 0.01 * (i % 3));
  return p;
}

RigidTransform yawAboutCentroid(const Points3& p, double deg, const Vec3& shift) {
  const Vec3 c = p.rowwise().mean();
  const Mat3 R = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, Vec3::UnitY()).toRotationMatrix();
  return {R, c - R * c + shift};
}

// Depth errors of +-8 mm along each point's CamR ray: what a stereo pair does not see from there.
Points3 withDepthErrors(const Points3& p, double mm) {
  Points3 out = p;
  for (long i = 0; i < p.cols(); ++i) out.col(i) += (i % 2 ? -1.0 : 1.0) * mm * 1e-3 * p.col(i).normalized();
  return out;
}

double worstImageError(const StereoRig& rig, const Points3& a, const Points3& b) {
  double worst = 0.0;
  for (long i = 0; i < a.cols(); ++i)
    worst = std::max({worst, (projectLeft(rig, a.col(i)) - projectLeft(rig, b.col(i))).norm(),
                      (projectRight(rig, a.col(i)) - projectRight(rig, b.col(i))).norm()});
  return worst;
}

const FineSupervisionOptions kFine{};
const StereoPointNoise kSetupNoise{kFine.start_fusion_setup_view_sigma_px, kFine.start_fusion_setup_disparity_sigma_px};
const StereoPointNoise kStartNoise{kFine.start_fusion_start_view_sigma_px, kFine.start_fusion_start_disparity_sigma_px};

// Turned 25 deg: the set-up cloud's 8 mm depth errors are ~1.2 px in the start frame's images;
// the start frame measures the points exactly; the fused model, carried by the same pose, must
// land within a quarter of that.
TEST(StartModelFusion, OnATurnedPanelTheFusedModelFollowsTheStartFrame) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 truth = doorCloud();
  const RigidTransform pose = yawAboutCentroid(truth, 25.0, Vec3(-0.03, 0.0, -0.2));
  const Points3 setup = withDepthErrors(truth, 8.0);
  const Points3 start = pose.applyAll(truth);
  const double setup_miss = worstImageError(rig, pose.applyAll(setup), start);
  ASSERT_GT(setup_miss, 1.0) << "the set-up errors do not show at this turn: the case tests nothing";
  const StartModelFusion f = fuseStartIntoModel(rig, setup, start, {}, pose, kSetupNoise, kStartNoise, kFine.start_fusion_chi2);
  EXPECT_EQ(f.fusedCount(), 10);
  const double fused_miss = worstImageError(rig, pose.applyAll(f.model), start);
  std::printf("set-up model misses the start frame by %.2f px, the fused model by %.2f px\n", setup_miss, fused_miss);
  EXPECT_LE(fused_miss, 0.25 * setup_miss);
  for (long i = 0; i < truth.cols(); ++i) EXPECT_GT(f.setup_image_sigma_px[size_t(i)], kStartNoise.view_sigma_px);
}

// At the set-up's viewpoint (a 2 cm shift, no turn) the start frame cannot see better than the
// set-up: the model stays the set-up cloud exactly, even with the start points' own errors.
TEST(StartModelFusion, AtTheSetupViewpointTheModelIsTheSetupCloud) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 truth = doorCloud();
  const RigidTransform pose = yawAboutCentroid(truth, 0.0, Vec3(0.02, 0.0, 0.0));
  const Points3 setup = withDepthErrors(truth, 4.0);
  const Points3 start = pose.applyAll(withDepthErrors(truth, -6.0));
  const StartModelFusion f = fuseStartIntoModel(rig, setup, start, {}, pose, kSetupNoise, kStartNoise, kFine.start_fusion_chi2);
  EXPECT_EQ(f.fusedCount(), 0);
  EXPECT_EQ(f.model, setup);
  for (long i = 0; i < truth.cols(); ++i) EXPECT_LT(f.setup_image_sigma_px[size_t(i)], kStartNoise.view_sigma_px);
}

// A start MF 40 mm off in depth (a re-initialization under an occluder: door-robot seed 3) or
// not measured in both views keeps its set-up point; the others are fused.
TEST(StartModelFusion, ADisagreeingOrUnmeasuredStartMfKeepsTheSetupPoint) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 truth = doorCloud();
  const RigidTransform pose = yawAboutCentroid(truth, 25.0, Vec3(0.0, 0.0, -0.2));
  const Points3 setup = withDepthErrors(truth, 3.0);
  Points3 start = pose.applyAll(truth);
  start.col(3) += 0.040 * start.col(3).normalized();
  std::vector<bool> measured(10, true);
  measured[6] = false;
  const StartModelFusion f = fuseStartIntoModel(rig, setup, start, measured, pose, kSetupNoise, kStartNoise, kFine.start_fusion_chi2);
  EXPECT_FALSE(f.fused[3]);
  EXPECT_GT(f.chi2[3], kFine.start_fusion_chi2);
  EXPECT_FALSE(f.fused[6]);
  EXPECT_TRUE(std::isnan(f.chi2[6]));
  EXPECT_EQ(f.model.col(3), setup.col(3));
  EXPECT_EQ(f.model.col(6), setup.col(6));
  EXPECT_EQ(f.fusedCount(), 8);
}

// With most of the per-view error common to both views, the depth is set by the disparity
// sigma: depth sigma = disparity sigma x Z^2 / (f b), the textbook stereo relation (the rig is
// verged, so within 15 %); the lateral sigma by the per-view one, Z / f per px.
TEST(StartModelFusion, DisparityNoiseSetsTheDepthUncertainty) {
  const StereoRig rig = defaultSspmeRig();
  const Vec3 x(0.1, -0.05, 3.1);
  const double f = rig.right.K(0, 0), b = rig.right_to_left.t.norm();
  for (const double disparity : {0.1, 0.2, 0.3}) {
    const Mat3 cov = stereoPointInformation(rig, x, StereoPointNoise{0.3, disparity}).inverse();
    Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
    const double depth_mm = 1e3 * std::sqrt(es.eigenvalues()(2));
    const double expected_mm = 1e3 * disparity * x.z() * x.z() / (f * b);
    EXPECT_NEAR(depth_mm, expected_mm, 0.15 * expected_mm) << "disparity sigma " << disparity;
    EXPECT_LT(1e3 * std::sqrt(es.eigenvalues()(1)), 1e3 * 0.3 * x.z() / f * 1.15);
  }
}

// door-rotated (arrives turned 25 deg from the set-up pose), tracked from the true MFs of frame
// kStart: every MF visible, every measurement clean. Supervision must keep the MFs within its
// own drift tolerance (image_drift_px, 1 px) of the truth. Without the fusion and the start
// windows the set-up model's depth errors, re-projected, put them farther (seed 1: ~1.7 px).
constexpr int kStart = 9, kFrames = 4;

double worstTrackedError(const Dataset& ds, const Truth& truth, const InitializationData& init, const TrackingOptions& o) {
  auto l0 = ds.loadFrame(kStart, View::Left), r0 = ds.loadFrame(kStart, View::Right);
  EXPECT_TRUE(l0.ok() && r0.ok());
  if (!l0 || !r0) return -1.0;
  const TruthPose& p0 = truth.frames.at(size_t(kStart)).pose;
  TrackingStart start{*l0, *r0, p0.mf_left, p0.mf_right, init.init_left, init.init_right,
                      init.mf_left, init.mf_right, init.mf_3d};
  auto ctl = TrackingController::create(ds.sspme, start, o);
  EXPECT_TRUE(ctl.ok()) << (ctl.ok() ? "" : ctl.message());
  if (!ctl) return -1.0;
  auto worstOf = [&](const TrackedFrame& f, int k) {
    const TruthPose& t = truth.frames.at(size_t(k)).pose;
    double w = 0;
    for (size_t i = 0; i < t.mf_left.size(); ++i)
      w = std::max({w, (f.mf_left[i] - t.mf_left[i]).norm(), (f.mf_right[i] - t.mf_right[i]).norm()});
    return w;
  };
  double worst = worstOf(ctl->last(), kStart);
  for (int k = kStart + 1; k < kStart + kFrames && k < ds.frameCount(); ++k) {
    auto l = ds.loadFrame(k, View::Left), r = ds.loadFrame(k, View::Right);
    EXPECT_TRUE(l.ok() && r.ok());
    if (!l || !r) return -1.0;
    auto f = ctl->track(*l, *r);
    EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.message());
    if (!f) return -1.0;
    worst = std::max(worst, worstOf(*f, k));
  }
  return worst;
}

TEST(StartModelFusionSim, ATurnedArrivalIsNotTrackedWorseThanItsMeasurements) {
  if (std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "panelmark sim not available at " << test::panelmarkBinary();
  const std::string dir = test::renderSim("pm_startfusion_sim", "door-rotated", "door-rotated", "", kStart + kFrames);
  ASSERT_FALSE(dir.empty()) << "panelmark sim failed";
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  const TrackingOptions with{};
  TrackingOptions without;
  without.fine.start_fusion = false;
  without.reference.start_appearance = false;
  const double w = worstTrackedError(*ds, *truth, *init, with);
  const double wo = worstTrackedError(*ds, *truth, *init, without);
  std::printf("door-rotated from the true MFs of frame %d, worst MF over %d frames: %.2f px with the fusion, %.2f without\n",
              kStart, kFrames, w, wo);
  ASSERT_GE(w, 0.0);
  EXPECT_LE(w, with.fine.image_drift_px);
  EXPECT_GT(wo, with.fine.image_drift_px) << "the set-up model's error does not show: the render does not test the fusion";
}

}  // namespace
}  // namespace pm
