// SLS <-> CamR link (thesis 6.2.2): the Arun core on two matched MF clouds, the SLS 2D -> 3D
// step, and the normalized-space three-point variant. Synthetic MFs with pixel noise in both
// sensors, and the simulator's door-all truth MFs when `panelmark sim` can render them.

#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "engine/calib/sls_link.h"
#include "engine/calib/sls_link_accuracy.h"
#include "engine/calib/sls_link_session.h"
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

// The accuracy measures against known answers: a rigid error of the SSPME MFs passes into the
// link whole and leaves no Table 6.1 residual; an SLS error that the fit absorbs leaves the
// transferred MFs exact but the transform off by it at the MFs.
TEST(SlsLinkAccuracy, SeparatesTheLinkErrorFromItsInputs) {
  const RigidTransform Q{Eigen::AngleAxisd(0.09, Vec3::UnitY()).toRotationMatrix(), Vec3(-0.09, 0.0, 1.63)};
  const Points3 sls = doorMfs().colwise() + Vec3(0, 0, 1.4);
  const SlsLinkTruth truth{Q, sls, Q.applyAll(sls)};
  const Vec3 dz(0, 0, 0.002);
  // SSPME MFs all 2 mm too deep (a rigid error), SLS MFs exact.
  auto link = estimateSlsLink(sls, truth.mf_camR.colwise() + dz);
  ASSERT_TRUE(link.ok()) << link.message();
  auto a = slsLinkAccuracy(link->sls_left_to_camR, sls, truth.mf_camR.colwise() + dz, truth);
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_NEAR(a->transferred.rmse.z(), 0.002, 1e-9);
  EXPECT_NEAR(a->link_at_mfs.rmse.z(), 0.002, 1e-9);
  EXPECT_NEAR(a->sspme_mfs.rmse.z(), 0.002, 1e-9);
  EXPECT_LT(a->sls_mfs.rmse_norm, 1e-12);
  EXPECT_LT(a->fit_residual.rmse_norm, 1e-9);  // Table 6.1's measure does not see it
  EXPECT_NEAR(a->fit_residual.rmse_norm, link->transfer_errors.rmse_norm, 1e-12);
  // SLS MFs all 1 mm off along the SLS optical axis, SSPME exact: the fit moves the transform by
  // it, so the transferred (measured) MFs land on the truth while the true MFs do not.
  const Vec3 ds(0, 0, 0.001);
  auto link2 = estimateSlsLink(sls.colwise() + ds, truth.mf_camR);
  ASSERT_TRUE(link2.ok());
  auto b = slsLinkAccuracy(link2->sls_left_to_camR, sls.colwise() + ds, truth.mf_camR, truth);
  ASSERT_TRUE(b.ok());
  EXPECT_LT(b->transferred.rmse_norm, 1e-9);
  EXPECT_NEAR(b->link_at_mfs.rmse_norm, 0.001, 1e-9);
  EXPECT_NEAR(b->sls_mfs.rmse_norm, 0.001, 1e-9);
  EXPECT_NEAR(b->sls_mfs.rmse.z(), 0.001 * Q.R(2, 2), 1e-9);  // CamR axes: rotated by the true link
  // An MF left out (NaN) is skipped by every measure; mismatched counts are an error.
  Points3 gap = sls;
  gap.col(4).setConstant(std::nan(""));
  auto c = slsLinkAccuracy(Q, gap, truth.mf_camR, truth);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->transferred.count, 9);
  EXPECT_EQ(c->sspme_mfs.count, 9);
  EXPECT_EQ(c->link_at_mfs.count, 9);
  auto bad = slsLinkAccuracy(Q, sls.leftCols(9), truth.mf_camR, truth);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("9 measured SLS MFs"), std::string::npos) << bad.message();
}

TEST(SlsLink, SlsPairBadInputIsAnErrorNamingIt) {
  const StereoRig sls = defaultSlsRig();
  const cv::Mat img = cv::Mat::zeros(sls.left.height, sls.left.width, CV_8U);
  const std::vector<Vec2> clicks{{100, 100}, {900, 120}, {500, 700}};
  auto none = matchSlsMfs(img, img, {}, sls);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("clicks"), std::string::npos) << none.message();
  auto outside = matchSlsMfs(img, img, {{100, 100}, {5000, 10}}, sls);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.message().find("click 1"), std::string::npos) << outside.message();
  auto small = matchSlsMfs(cv::Mat::zeros(480, 640, CV_8U), img, clicks, sls);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.message().find("640x480"), std::string::npos) << small.message();
  // A featureless pair: nothing can be matched, and the link says how many MFs it got and why.
  auto blank = runSlsLink(img, img, clicks, sls, Points3::Random(3, 3));
  ASSERT_FALSE(blank.ok());
  EXPECT_NE(blank.message().find("matched in the SLS pair"), std::string::npos) << blank.message();
  auto count = runSlsLink(img, img, clicks, sls, Points3::Random(3, 4));
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.message().find("4 SSPME MFs"), std::string::npos) << count.message();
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

  // End to end on the rendered images (thesis 6.2.2): the SSPME's MFs from the set-up controller
  // on its init view (the panel at the pose truth/transforms.json's link refers to), the SLS
  // MFs matched in the SLS pair by matchSlsMfs, then the link.
  auto sl = ds->loadSlsFrame(View::Left), sr = ds->loadSlsFrame(View::Right);
  auto il = ds->loadInitFrame(0, View::Left), ir = ds->loadInitFrame(0, View::Right);
  auto bl = ds->loadBackground(0, View::Left), br = ds->loadBackground(0, View::Right);
  ASSERT_TRUE(sl.ok() && sr.ok() && il.ok() && ir.ok() && bl.ok() && br.ok());
  auto cam_setup = runSetup(SetupInput{"door", *il, *ir, *bl, *br, ds->init_clicks.points}, ds->sspme);
  ASSERT_TRUE(cam_setup.ok()) << cam_setup.message();
  auto link = runSlsLink(*sl, *sr, ds->sls_clicks.points, ds->sls, cam_setup->data.mf_3d);
  ASSERT_TRUE(link.ok()) << link.message();
  const SlsLinkTruth answer{truth->sls_left_to_camR, truth->sls.mf_3d, truth->init.mf_3d};
  // NaN columns of mf_sls_left (MFs the SLS pair did not match) are skipped by every measure.
  auto acc = slsLinkAccuracy(link->arun.sls_left_to_camR, link->mf_sls_left, cam_setup->data.mf_3d, answer);
  auto acc3 = slsLinkAccuracy(link->three_point.sls_left_to_camR, link->mf_sls_left, cam_setup->data.mf_3d, answer);
  ASSERT_TRUE(acc.ok() && acc3.ok()) << acc.message();
  // The SLS side alone: the same SLS MFs linked to the TRUE SSPME MFs.
  Points3 sls_used(3, long(link->mfs.size())), cam_true(3, long(link->mfs.size()));
  for (size_t k = 0; k < link->mfs.size(); ++k) {
    sls_used.col(long(k)) = link->mf_sls_left.col(link->mfs[k]);
    cam_true.col(long(k)) = truth->init.mf_3d.col(link->mfs[k]);
  }
  auto to_true = estimateSlsLink(sls_used, cam_true);
  ASSERT_TRUE(to_true.ok()) << to_true.message();
  auto acc_sls = slsLinkAccuracy(to_true->sls_left_to_camR, link->mf_sls_left, truth->init.mf_3d, answer);
  ASSERT_TRUE(acc_sls.ok()) << acc_sls.message();
  auto mm = [](const AxisErrors<3>& e) { return Vec3(1e3 * e.rmse); };
  const Vec3 t = mm(acc->transferred), l = mm(acc->link_at_mfs), ss = mm(acc->sls_mfs), sp = mm(acc->sspme_mfs),
             fr = mm(acc->fit_residual), t3 = mm(acc3->transferred), ts = mm(acc_sls->transferred);
  std::printf("door-all SLS link from the images, %zu of %zu MFs matched in the SLS pair, RMSE x/y/z mm:\n"
              "  transferred MFs vs truth %.2f %.2f %.2f (three-point %.2f %.2f %.2f); link at the MFs %.2f %.2f %.2f;\n"
              "  inputs vs truth: SLS MFs %.2f %.2f %.2f, SSPME MFs %.2f %.2f %.2f; Table 6.1 residual %.2f %.2f %.2f;\n"
              "  with the true SSPME MFs (SLS side alone): transferred %.2f %.2f %.2f\n",
              link->mfs.size(), ds->sls_clicks.points.size(), t.x(), t.y(), t.z(), t3.x(), t3.y(), t3.z(), l.x(), l.y(),
              l.z(), ss.x(), ss.y(), ss.z(), sp.x(), sp.y(), sp.z(), fr.x(), fr.y(), fr.z(), ts.x(), ts.y(), ts.z());
  for (size_t i = 0; i < link->matches.why_not.size(); ++i)
    if (!link->matches.matched[i]) std::printf("  SLS MF %zu not used: %s\n", i, link->matches.why_not[i].c_str());
  // The SLS pair's matches: a rejected MF is rare (door-all seeds 1-7: 2 in 70), and at least
  // 8 of 10 keep the fit over-determined enough to average the SSPME's errors.
  EXPECT_GE(link->mfs.size(), 8u);
  // The report's residual is Table 6.1's measure of the fit.
  EXPECT_NEAR(acc->fit_residual.rmse_norm, link->arun.transfer_errors.rmse_norm, 1e-12);
  // The SLS side (our part): every axis of its 3D MFs within the 3 mm of the acceptance
  // (door-all seeds 1-7: x <= 0.49, y <= 0.26, z <= 1.69 mm in CamR axes; with the set-up's
  // coarse gate on the SLS pair it was 25-28 mm in Z on seeds 1 and 3), and linked to exact SSPME
  // MFs the transferred MFs meet the acceptance (seeds 1-3: z 1.67 / 1.15 / 0.76 mm).
  EXPECT_LT(acc->sls_mfs.rmse.maxCoeff(), 0.003);
  EXPECT_LT(acc_sls->transferred.rmse.maxCoeff(), 0.003);
  // Issue 6's acceptance: transferred MFs within 3 mm RMSE per axis of the truth. Door-all seeds
  // 1-7: x <= 0.52, y <= 0.33, z 1.73 / 2.46 / 2.11 / 2.07 / 1.46 / 1.16 / 1.68 mm. Z missed on
  // seeds 3, 4 (3.33 / 3.05 mm) until the simulator's regular 4x4 supersampling grid, which put
  // a 0.13 px bias into the SSPME MFs' disparity, was replaced (docs/calibration.md, "Root
  // cause"). The link must also not be worse in Z than the SSPME MFs it is fed.
  EXPECT_LT(acc->transferred.rmse.x(), 0.003);
  EXPECT_LT(acc->transferred.rmse.y(), 0.003);
  EXPECT_LT(acc->transferred.rmse.z(), 0.003);
  EXPECT_LT(acc->transferred.rmse.z(), acc->sspme_mfs.rmse.z());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pm::calib
