// Acceptance on the simulated calibration sessions (issue 6), against their truth files:
// calib-stereo: focal lengths within 0.2 % and baseline within 1 mm; calib-wand: baseline
// within 2 mm; calib-robot: Q_CamR/Base within 2 mm and 0.1 deg with 0.3 px corner noise.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/calib/calibration_session.h"
#include "engine/calib/intrinsics_file.h"
#include "engine/calib/robot_calibration.h"
#include "engine/calib/stereo_calibration.h"
#include "engine/calib/wand_calibration.h"
#include "engine/geometry/rig_file.h"
#include "engine/sim/calibration_sessions.h"

namespace pm::calib {
namespace {

namespace fs = std::filesystem;

std::string render(const std::string& name, unsigned seed, int views = 0) {
  const fs::path dir = fs::temp_directory_path() / ("pm_calib_" + name + "_" + std::to_string(seed) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::CalibrationSessionRequest r;
  r.name = name;
  r.out_dir = dir.string();
  r.seed = seed;
  r.views = views;
  const Status s = sim::renderCalibrationSession(r);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.message());
  return dir.string();
}

RigidTransform poseFrom(const nlohmann::json& j) {
  RigidTransform T;
  for (int i = 0; i < 9; ++i) T.R(i / 3, i % 3) = j["R"][size_t(i)].get<double>();
  for (int i = 0; i < 3; ++i) T.t(i) = j["T"][size_t(i)].get<double>();
  return T;
}

TEST(SimSessions, StereoFocalWithinPointTwoPercentBaselineWithinOneMillimetre) {
  const std::string dir = render("calib-stereo", 7);
  auto s = readCalibrationSession(dir);
  ASSERT_TRUE(s.ok()) << s.message();
  auto pairs = detectPairs(s->left, s->right, s->board);
  ASSERT_TRUE(pairs.ok()) << pairs.message();
  for (const auto& rej : pairs->rejected) std::printf("not detected: %s\n", rej.reason.c_str());
  auto r = calibrateStereo(pairs->left, pairs->right, s->board);
  ASSERT_TRUE(r.ok()) << r.message();
  for (const auto& rej : r->rejected) std::printf("rejected %s: %s\n", rej.source.c_str(), rej.reason.c_str());
  auto truth = readRigFile(dir + "/truth/rig.yml");
  ASSERT_TRUE(truth.ok());
  const double efl = r->rig.left.K(0, 0) / truth->left.K(0, 0) - 1, efr = r->rig.right.K(0, 0) / truth->right.K(0, 0) - 1;
  const double efyl = r->rig.left.K(1, 1) / truth->left.K(1, 1) - 1, efyr = r->rig.right.K(1, 1) / truth->right.K(1, 1) - 1;
  const double eb = r->rig.baseline() - truth->baseline();
  std::printf("calib-stereo: pairs %d/%d rms %.3f px epi %.3f px; fx err L %.4f%% R %.4f%%, fy L %.4f%% R %.4f%%, baseline err %.3f mm\n",
              r->pairs_used, r->pairs_given, r->rms_stereo_px, r->epipolar_mean_px, 100 * efl, 100 * efr, 100 * efyl, 100 * efyr, 1e3 * eb);
  EXPECT_LT(std::abs(efl), 0.002);
  EXPECT_LT(std::abs(efr), 0.002);
  EXPECT_LT(std::abs(efyl), 0.002);
  EXPECT_LT(std::abs(efyr), 0.002);
  EXPECT_LT(std::abs(eb), 0.001);
  // The per-camera intrinsics held fixed in the joint stage: the same acceptance.
  StereoCalibrationOptions fixed;
  fixed.refine_intrinsics = false;
  auto f = calibrateStereo(pairs->left, pairs->right, s->board, fixed);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->rig.left.K, f->left_mono.camera.K);
  std::printf("calib-stereo, intrinsics fixed: baseline err %.3f mm, rms %.3f px\n",
              1e3 * (f->rig.baseline() - truth->baseline()), f->rms_stereo_px);
  EXPECT_LT(std::abs(f->rig.baseline() - truth->baseline()), 0.001);
  fs::remove_all(dir);
}

TEST(SimSessions, WandBaselineWithinTwoMillimetresAndHiddenLedFramesReported) {
  const std::string dir = render("calib-wand", 3);
  auto s = readCalibrationSession(dir);
  ASSERT_TRUE(s.ok()) << s.message();
  auto det = detectWandFrames(s->left, s->right);
  ASSERT_TRUE(det.ok()) << det.message();
  // The session hides one LED in 2 of every 12 frames: each must be skipped and named.
  EXPECT_EQ(det->skipped.size(), 10u);
  for (const auto& sk : det->skipped) EXPECT_NE(sk.reason.find("1 LED blob"), std::string::npos) << sk.reason;
  auto L = readCameraFile(s->left_intrinsics);
  auto R = readCameraFile(s->right_intrinsics);
  ASSERT_TRUE(L.ok() && R.ok());
  WandCalibrationOptions o;
  o.led_distance_m = s->led_distance_m;
  auto r = calibrateWand(det->frames, *L, *R, o);
  ASSERT_TRUE(r.ok()) << r.message();
  auto truth = readRigFile(dir + "/truth/rig.yml");
  const double eb = r->baseline_m - truth->baseline();
  const auto te = compareTransforms(r->rig.right_to_left, truth->right_to_left);
  std::printf("calib-wand: frames %d/%d, baseline err %.3f mm (before BA %.3f mm), rot err %.4f deg, rms L %.3f R %.3f px (before %.3f)\n",
              r->frames_used, r->frames_given, 1e3 * eb, 1e3 * (r->initial_baseline_m - truth->baseline()), te.rotation_deg,
              r->rms_left_px, r->rms_right_px, r->initial_rms_px);
  EXPECT_LT(std::abs(eb), 0.002);
  EXPECT_LT(te.rotation_deg, 0.1);
  fs::remove_all(dir);
}

TEST(SimSessions, RobotWithinTwoMillimetresAndATenthOfADegree) {
  const std::string dir = render("calib-robot", 5);
  auto s = readCalibrationSession(dir);
  ASSERT_TRUE(s.ok()) << s.message();
  auto rig = readRigFile(s->rig_file);
  auto poses = readRobotPoses(s->robot_poses_file);
  ASSERT_TRUE(rig.ok() && poses.ok());
  auto pairs = detectPairs(s->left, s->right, s->board);
  ASSERT_TRUE(pairs.ok());
  ASSERT_TRUE(pairs->rejected.empty()) << pairs->rejected[0].reason;
  std::vector<RobotPoseObservation> obs;
  for (size_t i = 0; i < pairs->left.size(); ++i) obs.push_back({s->indices[i], pairs->left[i], pairs->right[i]});
  RobotCalibrationOptions o;
  o.board_offset_m = s->board_offset_m;
  auto r = calibrateRobot(*rig, obs, *poses, s->board, o);
  ASSERT_TRUE(r.ok()) << r.message();
  std::ifstream in(dir + "/truth/robot.json");
  nlohmann::json tj;
  in >> tj;
  const RigidTransform truth = poseFrom(tj["camR_to_robot_base"]);
  for (const auto* m : {&r->arun, &r->refined, &r->average, &r->opencv}) {
    const auto e = compareTransforms(m->camR_to_base, truth);
    std::printf("calib-robot %s: translation err %.3f mm, rotation err %.4f deg, residual rmse %.2f mm\n",
                m->method.c_str(), 1e3 * e.translation_m, e.rotation_deg, 1e3 * m->residuals.rmse_norm);
  }
  const auto e = compareTransforms(r->arun.camR_to_base, truth);
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.1);
  // The reprojection refinement starts from Arun and may only lower the image residual.
  EXPECT_EQ(r->refined.method, "arun_refined_reprojection");
  EXPECT_LT(r->refined_rms_px, r->arun_rms_px);
  const auto er = compareTransforms(r->refined.camR_to_base, truth);
  EXPECT_LT(er.translation_m, 0.002);
  EXPECT_LT(er.rotation_deg, 0.1);
  EXPECT_LT(r->epipolar_residual_after, r->epipolar_residual_before * 1e-3);
  // After Sampson the two rays meet, so the mid-point and the linear DLT agree closely.
  RobotCalibrationOptions mid = o;
  mid.triangulation = TriangulationMethod::MidPoint;
  auto m = calibrateRobot(*rig, obs, *poses, s->board, mid);
  ASSERT_TRUE(m.ok()) << m.message();
  const auto em = compareTransforms(m->arun.camR_to_base, truth);
  std::printf("calib-robot mid-point triangulation: translation err %.3f mm, rotation err %.4f deg\n",
              1e3 * em.translation_m, em.rotation_deg);
  EXPECT_LT(compareTransforms(m->arun.camR_to_base, r->arun.camR_to_base).translation_m, 0.5e-3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pm::calib
