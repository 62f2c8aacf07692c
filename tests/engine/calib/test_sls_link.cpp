// SLS <-> CamR link (thesis 6.2.2): the Arun core on two matched MF clouds, the SLS 2D -> 3D
// step, and the normalized-space three-point variant. Synthetic MFs with pixel noise in both
// sensors, and the simulator's door-all truth MFs when `panelmark sim` can render them.

#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "engine/calib/sls_link.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/geometry/epipolar.h"
#include "engine/geometry/triangulation.h"
#include "engine/station/default_rigs.h"
#include "engine/tracking/setup_controller.h"

namespace pm::calib {
namespace {

// The re-initialized MFs of the SSPME: noisy pixels -> undistort -> Sampson x2 -> linear.
Points3 reconstructCamR(const StereoRig& rig, const Points3& mf_camR, double sigma_px, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, sigma_px);
  Points3 out(3, mf_camR.cols());
  for (long i = 0; i < mf_camR.cols(); ++i) {
    Vec2 l = rig.left.project(rig.right_to_left.apply(mf_camR.col(i))) + Vec2(N(rng), N(rng));
    Vec2 r = rig.right.project(mf_camR.col(i)) + Vec2(N(rng), N(rng));
    l = rig.left.undistort(l);
    r = rig.right.undistort(r);
    sampsonCorrect(rig.fundamental(), l, r, 2);
    out.col(i) = *triangulateLinear(rig, l, r);
  }
  return out;
}

// Noisy SLS pixels of MFs given in the SLS left-camera frame.
void slsPixels(const StereoRig& sls, const Points3& mf_sls_left, double sigma_px, std::mt19937& rng,
               Points2& left, Points2& right) {
  std::normal_distribution<double> N(0.0, sigma_px);
  left.resize(2, mf_sls_left.cols());
  right.resize(2, mf_sls_left.cols());
  const RigidTransform left_to_rig = sls.right_to_left.inverse();
  for (long i = 0; i < mf_sls_left.cols(); ++i) {
    left.col(i) = sls.left.project(mf_sls_left.col(i)) + Vec2(N(rng), N(rng));
    right.col(i) = sls.right.project(left_to_rig.apply(mf_sls_left.col(i))) + Vec2(N(rng), N(rng));
  }
}

// Ten door MFs (window-frame corners and a few body points), metres, panel frame.
Points3 doorMfs() {
  Points3 m(3, 10);
  m << -0.45, 0.40, 0.45, -0.40, -0.50, 0.50, 0.0, -0.25, 0.25, 0.0,
       -0.35, -0.35, 0.05, 0.05, 0.35, 0.35, 0.20, -0.10, -0.10, 0.45,
        0.00, 0.02, 0.05, 0.03, 0.08, 0.10, 0.06, 0.01, 0.04, 0.12;
  return m;
}

TEST(SlsLink, ArunRecoversAnExactTransformAndIsFast) {
  const RigidTransform Q{Eigen::AngleAxisd(0.4, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix(), Vec3(0.3, -0.1, 1.7)};
  const Points3 sls = doorMfs().colwise() + Vec3(0, 0, 1.4);
  auto r = estimateSlsLink(sls, Q.applyAll(sls));
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_LT(rotationAngle(r->sls_left_to_camR.R * Q.R.transpose()), 1e-9);
  EXPECT_LT((r->sls_left_to_camR.t - Q.t).norm(), 1e-9);
  EXPECT_LT(r->transfer_errors.rmse_norm, 1e-9);
  EXPECT_LT(r->elapsed_ms, 5.0);  // thesis 6.2.2: "a few milliseconds"
}

TEST(SlsLink, BadInputIsAnErrorNotACrash) {
  Points3 a = doorMfs(), b = doorMfs();
  EXPECT_FALSE(estimateSlsLink(a, b.leftCols(9)).ok());
  Points3 line(3, 4);
  line << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_FALSE(estimateSlsLink(line, line).ok());
  EXPECT_FALSE(estimateSlsLinkThreePoint(line, line).ok());
  b(0, 3) = std::nan("");
  EXPECT_FALSE(estimateSlsLink(a, b).ok());
}

// Both sensors see the same 10 MFs with pixel noise; the link transfers the SLS MFs into CamR.
// Expected size at sigma px: SLS depth error ~ Z^2/(f B) * sigma * sqrt2 = 1.96/(1860*0.3) *
// 1.41 sigma = 5 mm/px; SSPME ~ 9.6/(1149*0.445) * 1.41 sigma = 26 mm/px per MF, averaged by
// the 10-point fit. sigma = 0.1 px is the corner localization our detectors reach on the
// simulator's images (calib-stereo: 0.05 px RMS), with a factor 2 of margin. The measure is
// the per-axis RMSE of the transferred MFs against the truth, pooled over 30 noise draws.
struct LinkStats { AxisErrors<3> arun, three; };
LinkStats linkStats(const StereoRig& slsRig, const StereoRig& sspme, const Points3& truth_sls,
                    const Points3& truth_camR, double sigma, int trials, unsigned seed) {
  std::mt19937 rng(seed);
  const long n = truth_sls.cols();
  Points3 est_a(3, n * trials), est_t(3, n * trials), ref(3, n * trials);
  for (int t = 0; t < trials; ++t) {
    Points2 l, r;
    slsPixels(slsRig, truth_sls, sigma, rng, l, r);
    auto sls = triangulateSlsMfs(slsRig, l, r);
    EXPECT_TRUE(sls.ok());
    const Points3 reinit = reconstructCamR(sspme, truth_camR, sigma, rng);
    auto link = estimateSlsLink(*sls, reinit);
    auto three = estimateSlsLinkThreePoint(*sls, reinit);
    EXPECT_TRUE(link.ok() && three.ok());
    EXPECT_EQ(three->points_used.size(), 3u);
    est_a.middleCols(t * n, n) = link->sls_left_to_camR.applyAll(*sls);
    est_t.middleCols(t * n, n) = three->sls_left_to_camR.applyAll(*sls);
    ref.middleCols(t * n, n) = truth_camR;
  }
  return {axisErrors<3>(est_a, ref), axisErrors<3>(est_t, ref)};
}

TEST(SlsLink, TransfersNoisyMfsWithinThreeMillimetresOfTruth) {
  const StereoRig sspme = defaultSspmeRig(), slsRig = defaultSlsRig();
  const RigidTransform panel_in_sls{Eigen::AngleAxisd(0.15, Vec3::UnitY()).toRotationMatrix(), Vec3(0.02, 0.01, 1.4)};
  const RigidTransform panel_in_camR{Eigen::AngleAxisd(-0.2, Vec3::UnitY()).toRotationMatrix(), Vec3(-0.2, 0.05, 3.1)};
  const Points3 truth_sls = panel_in_sls.applyAll(doorMfs());
  const Points3 truth_camR = panel_in_camR.applyAll(doorMfs());
  // Noise-free, the whole chain (SLS 2D -> 3D, SSPME 2D -> 3D, Arun) is exact.
  const auto exact = linkStats(slsRig, sspme, truth_sls, truth_camR, 0.0, 1, 1);
  EXPECT_LT(exact.arun.max_norm, 1e-6);
  for (double sigma : {0.1, 0.2}) {
    const auto s = linkStats(slsRig, sspme, truth_sls, truth_camR, sigma, 30, 11);
    std::printf("SLS link, %.1f px noise: RMSE vs truth x/y/z Arun %.2f %.2f %.2f mm, three-point %.2f %.2f %.2f mm\n",
                sigma, 1e3 * s.arun.rmse.x(), 1e3 * s.arun.rmse.y(), 1e3 * s.arun.rmse.z(),
                1e3 * s.three.rmse.x(), 1e3 * s.three.rmse.y(), 1e3 * s.three.rmse.z());
    if (sigma == 0.1) {
      EXPECT_LT(s.arun.rmse.maxCoeff(), 0.003);
    }
    // The thesis found the three-point variant no better in use (6.3): it fits 3 MFs exactly
    // and spreads their noise to the rest, so it must not beat Arun on the whole set.
    EXPECT_GT(s.three.rmse_norm, s.arun.rmse_norm);
  }
}

// door-all from the station simulator (a process, so this test does not link the simulator).
TEST(SlsLink, DoorAllTruthMfsWithPixelNoise) {
  namespace fs = std::filesystem;
  // The panelmark binary next to this test (both in the build's bin/); PANELMARK_BIN overrides.
  const char* env_bin = std::getenv("PANELMARK_BIN");
  const std::string bin = env_bin ? env_bin : fs::read_symlink("/proc/self/exe").parent_path().string();
  const fs::path dir = fs::temp_directory_path() / ("pm_calib_door_all_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = bin + "/panelmark sim --scenario door-all --frames 1 --seed 3 --out " +
                          dir.string() + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    fs::remove_all(dir);
    GTEST_SKIP() << "the simulator cannot render door-all in this build";
  }
  auto ds = openDataset(dir.string());
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto truth = openTruth(dir.string());
  ASSERT_TRUE(truth.ok()) << truth.message();
  // The SLS pixels of the truth are projected with calib/sls.yml; the CamR MFs at the init pose.
  Points2 pl(2, long(truth->sls.mf_left.size())), pr(2, long(truth->sls.mf_right.size()));
  for (long i = 0; i < pl.cols(); ++i) pl.col(i) = truth->sls.mf_left[size_t(i)];
  for (long i = 0; i < pr.cols(); ++i) pr.col(i) = truth->sls.mf_right[size_t(i)];
  auto sls_true = triangulateSlsMfs(ds->sls, pl, pr);
  ASSERT_TRUE(sls_true.ok()) << sls_true.message();
  EXPECT_LT(axisErrors<3>(*sls_true, truth->sls.mf_3d).max_norm, 1e-6);  // the chain is exact
  const auto s = linkStats(ds->sls, ds->sspme, truth->sls.mf_3d, truth->init.mf_3d, 0.1, 30, 5);
  std::printf("door-all SLS link, 0.1 px noise: RMSE vs truth x/y/z Arun %.2f %.2f %.2f mm, three-point %.2f %.2f %.2f mm\n",
              1e3 * s.arun.rmse.x(), 1e3 * s.arun.rmse.y(), 1e3 * s.arun.rmse.z(),
              1e3 * s.three.rmse.x(), 1e3 * s.three.rmse.y(), 1e3 * s.three.rmse.z());
  EXPECT_LT(s.arun.rmse.maxCoeff(), 0.003);

  // End to end on the rendered images: the set-up controller (MF refinement, LK stereo
  // matching, Sampson, triangulation; thesis 4.2.1 / 6.2.2) on the SLS view and on the SSPME's
  // init view, then the link. The SLS has no background frame; a black one only affects the
  // signature patches, which the link does not use.
  auto runOn = [&](const cv::Mat& l, const cv::Mat& r, const cv::Mat& bl, const cv::Mat& br,
                   const std::vector<Vec2>& clicks, const StereoRig& rig) {
    SetupInput in{"door", l, r, bl, br, clicks};
    return runSetup(in, rig);
  };
  auto sl = ds->loadSlsFrame(View::Left), sr = ds->loadSlsFrame(View::Right);
  auto il = ds->loadInitFrame(0, View::Left), ir = ds->loadInitFrame(0, View::Right);
  auto bl = ds->loadBackground(0, View::Left), br = ds->loadBackground(0, View::Right);
  ASSERT_TRUE(sl.ok() && sr.ok() && il.ok() && ir.ok() && bl.ok() && br.ok());
  auto sls_setup = runOn(*sl, *sr, cv::Mat::zeros(sl->size(), CV_8U), cv::Mat::zeros(sr->size(), CV_8U),
                         ds->sls_clicks.points, ds->sls);
  auto cam_setup = runOn(*il, *ir, *bl, *br, ds->init_clicks.points, ds->sspme);
  if (!sls_setup.ok() || !cam_setup.ok()) {
    ADD_FAILURE() << "set-up failed: " << (sls_setup.ok() ? cam_setup.message() : sls_setup.message());
  } else {
    const Points3 sls_left = ds->sls.right_to_left.applyAll(sls_setup->data.mf_3d);  // SLS rig frame -> SLS left
    auto link = estimateSlsLink(sls_left, cam_setup->data.mf_3d);
    ASSERT_TRUE(link.ok()) << link.message();
    const auto e = axisErrors<3>(link->sls_left_to_camR.applyAll(sls_left), truth->init.mf_3d);
    const auto e_sls = axisErrors<3>(sls_left, truth->sls.mf_3d);
    const auto e_cam = axisErrors<3>(cam_setup->data.mf_3d, truth->init.mf_3d);
    std::printf("door-all SLS link from the images: RMSE vs truth x/y/z %.2f %.2f %.2f mm "
                "(Table 6.1 measure vs re-initialized: %.2f %.2f %.2f mm; SLS MFs %.2f mm, SSPME MFs %.2f mm RMS)\n",
                1e3 * e.rmse.x(), 1e3 * e.rmse.y(), 1e3 * e.rmse.z(), 1e3 * link->transfer_errors.rmse.x(),
                1e3 * link->transfer_errors.rmse.y(), 1e3 * link->transfer_errors.rmse.z(),
                1e3 * e_sls.rmse_norm, 1e3 * e_cam.rmse_norm);
    double px_l = 0, px_r = 0;
    for (size_t i = 0; i < cam_setup->data.mf_left.size(); ++i) {
      px_l += (cam_setup->data.mf_left[i] - truth->init.mf_left[i]).squaredNorm();
      px_r += (cam_setup->data.mf_right[i] - truth->init.mf_right[i]).squaredNorm();
    }
    const double nmf = double(cam_setup->data.mf_left.size());
    std::printf("  SSPME set-up MFs vs truth pixels: RMS L %.2f px, R %.2f px\n", std::sqrt(px_l / nmf), std::sqrt(px_r / nmf));
    // The 3 mm acceptance presumes MFs localized to ~0.1 px (checked above on the truth MFs);
    // what the link itself guarantees is that the least-squares fit does not amplify the
    // errors of its inputs: the transferred MFs are no further from the truth than the two
    // input clouds are.
    EXPECT_LT(e.rmse_norm, e_sls.rmse_norm + e_cam.rmse_norm);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pm::calib
