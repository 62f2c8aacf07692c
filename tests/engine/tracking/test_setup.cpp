// Set-up, object detection and re-initialization on a synthetic station with known truth
// (setup_scene.h). Tolerances: on this scene's noise-free frames cornerSubPix (8-bit, 0.7 px
// blur, 22-48 grey-level corners, some 77/103 deg) is biased by up to 0.25 px; sigma-2 noise adds
// ~0.2-0.3 px on the 22-level corners, so refined MFs are held to 0.45 px RMS / 0.8 px max.
// Issue 5 asks re-initialization for <= 0.6 px RMS over theta_Y in [-30, 30] deg x dz in
// [-45, 45] cm; 3D: 0.3 px of disparity is ~6 mm of depth at 3.1 m.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/detector_comparison.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/object_detector.h"
#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/mf_local_search.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/setup_controller.h"
#include "engine/tracking/start_noise_estimate.h"
#include "tests/engine/tracking/point_errors.h"
#include "tests/engine/tracking/setup_scene.h"

namespace pm {
namespace {

using test::PointErrors;
using test::pointErrors;

namespace fs = std::filesystem;


// One shared scene and set-up: rendering is the slow part.
struct Fixture {
  test::SetupScene scene;
  test::SetupFrame init;
  cv::Mat bg_left, bg_right;
  std::vector<Vec2> clicks;
  Fixture() {
    init = scene.render(test::SetupScene::initPose());
    bg_left = scene.background(0);
    bg_right = scene.background(1);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> off(-3.0, 3.0);  // an engineer's approximate click
    for (const auto& p : init.mf_left) clicks.push_back(p + Vec2(off(rng), off(rng)));
  }
  SetupInput input() const {
    return {"door", init.left, init.right, bg_left, bg_right, clicks};
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

TEST(MfRefinement, ClicksWithin3PxConvergeToTheTrueCorners) {
  auto& f = fixture();
  const RefinedMfs r = refineMfs(f.init.left, f.clicks, MfRefinementOptions{});
  for (bool ok : r.refined) EXPECT_TRUE(ok);
  const PointErrors before = pointErrors(f.clicks, f.init.mf_left), after = pointErrors(r.points, f.init.mf_left);
  std::printf("MF refinement (CamL): clicks %.2f px RMS -> %.3f px RMS, max %.3f px\n", before.rms,
              after.rms, after.max);
  EXPECT_LT(after.rms, 0.45);
  EXPECT_LT(after.max, 0.8);
  EXPECT_LT(after.rms, before.rms / 4);
}

// A blurred corner and, nearer the click inside the same 9x9 window, a faint dark speck of the
// kind sensor noise makes: both pass T_Shi_Tomasi (the speck's response is 0.03 of the corner's,
// as a noise corner's was 0.05 in the door render this rule comes from); the MF is the window's
// strong corner.
TEST(MfRefinement, TheWindowsStrongCornerWinsOverANearerFaintOne) {
  cv::Mat img(120, 120, CV_8UC1, cv::Scalar(150));
  const Vec2 vertex(56.3, 64.6);  // the dark quadrant is x < 56.3, y > 64.6
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (x + 0.5 < vertex.x() && y + 0.5 > vertex.y()) img.at<uchar>(y, x) = 115;
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);  // the optical blur
  const Vec2 click = vertex + Vec2(2.0, -2.5);
  // 2x2 px, 2 grey darker, centred 4.2 px from the click (the corner is 5.8 px from it)
  img(cv::Rect(static_cast<int>(std::lround(click.x() + 2)), static_cast<int>(std::lround(click.y() - 4)), 2, 2)) -=
      cv::Scalar(2);
  MfRefinementOptions nearest;
  nearest.min_window_response_ratio = 0.0;  // the nearest corner, whatever its response
  nearest.corner_model.enabled = false;     // cornerSubPix's points, so the choice is what is seen
  MfRefinementOptions o;
  o.corner_model.enabled = false;
  const RefinedMfs old_rule = refineMfs(img, {click}, nearest), r = refineMfs(img, {click}, o);
  std::printf("nearest corner %.2f px from the vertex, window's strong corner %.2f px\n",
              (old_rule.points[0] - vertex).norm(), (r.points[0] - vertex).norm());
  ASSERT_TRUE(old_rule.refined[0]);
  EXPECT_GT((old_rule.points[0] - vertex).norm(), 5.0);  // the speck: the case the rule is for
  ASSERT_TRUE(r.refined[0]);
  EXPECT_LT((r.points[0] - vertex).norm(), 1.5);  // cornerSubPix on a blurred wedge (~1 px bias)
}

TEST(MfRefinement, RoiIsTheBoundingBoxGrownByTheReserveAndClipped) {
  const cv::Rect r = mfRoi({Vec2(10, 100), Vec2(200, 300)}, 20, cv::Size(640, 480));
  EXPECT_EQ(r.x, 0);  // 10 - 20 clipped
  EXPECT_EQ(r.y, 80);
  EXPECT_EQ(r.x + r.width, 221);
  EXPECT_EQ(r.y + r.height, 321);
}

TEST(CoarseGate, CorrectsAWrongMatchAndReplenishesAMissingOne) {
  std::vector<Vec2> ref{{100, 100}, {200, 100}, {200, 180}, {100, 180}, {150, 140}};
  const Vec2 disparity(-30.5, 1.0);
  std::vector<Vec2> to;
  for (const auto& p : ref) to.push_back(p + disparity);
  std::vector<bool> valid(ref.size(), true);
  to[2] += Vec2(12, -7);  // an LK outlier
  valid[4] = false;       // rejected by the residual gate
  std::vector<SupervisionEvent> ev;
  const GateResult g = coarseGate(ref, ref, to, valid, CoarseGateOptions{}, View::Right, &ev);
  ASSERT_TRUE(g.winner_found);
  EXPECT_NE(g.winner_i, 2);
  EXPECT_NE(g.winner_j, 2);
  EXPECT_LT((g.points[2] - (ref[2] + disparity)).norm(), 1e-9);
  EXPECT_LT((g.points[4] - (ref[4] + disparity)).norm(), 1e-9);
  EXPECT_FALSE(g.accepted[2]);
  EXPECT_TRUE(g.accepted[0]);
  int corrected = 0, replenished = 0;
  for (const auto& e : ev) {
    corrected += e.kind == "corrected" && e.mf == 2;
    replenished += e.kind == "replenished" && e.mf == 4;
  }
  EXPECT_EQ(corrected, 1);
  EXPECT_EQ(replenished, 1);
}

TEST(CoarseGate, NoWinnerWhenEveryPairDisagreesWithTheTopology) {
  std::vector<Vec2> ref{{100, 100}, {200, 100}, {200, 180}};
  std::vector<Vec2> to{{100, 100}, {230, 100}, {150, 240}};  // scaled/sheared far beyond +-4 px
  const GateResult g = coarseGate(ref, ref, to, {true, true, true}, CoarseGateOptions{}, View::Left, nullptr);
  EXPECT_FALSE(g.winner_found);
}

TEST(Setup, ProducesStereoMfsAnd3dCloseToTruth) {
  auto& f = fixture();
  auto rep = runSetup(f.input(), f.scene.rig());
  ASSERT_TRUE(rep.ok()) << rep.message();
  const auto& d = rep->data;
  ASSERT_EQ(d.mfCount(), 10);
  const PointErrors el = pointErrors(d.mf_left, f.init.mf_left), er = pointErrors(d.mf_right, f.init.mf_right);
  double ex = 0, ey = 0, ez = 0;
  for (int i = 0; i < 10; ++i) {
    const Vec3 e = d.mf_3d.col(i) - f.init.mf_3d.col(i);
    ex += e.x() * e.x(); ey += e.y() * e.y(); ez += e.z() * e.z();
  }
  ex = std::sqrt(ex / 10) * 1e3; ey = std::sqrt(ey / 10) * 1e3; ez = std::sqrt(ez / 10) * 1e3;
  std::printf("set-up: CamL %.3f px RMS (max %.3f), CamR %.3f px RMS (max %.3f); 3D RMSE %.2f / %.2f / %.2f mm; "
              "epipolar before Sampson %.3f px\n", el.rms, el.max, er.rms, er.max, ex, ey, ez,
              rep->max_epipolar_before_px);
  EXPECT_LT(el.rms, 0.45);
  EXPECT_LT(er.rms, 0.45);
  // 0.3 px of disparity is ~6 mm of depth at 3.1 m (issue 5); lateral ~0.3 px = 0.8 mm.
  EXPECT_LT(ex, 1.5);
  EXPECT_LT(ey, 1.5);
  EXPECT_LT(ez, 6.0);
  // Signature patches: 21x21 away from the border, 0/1 valued, and not all ones near the
  // window opening (the opening shows the background).
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(d.patches_left[i].size(), cv::Size(21, 21));
    double mx;
    cv::minMaxLoc(d.patches_left[i], nullptr, &mx);
    EXPECT_LE(mx, 1.0);
  }
  EXPECT_LT(cv::countNonZero(d.patches_left[4]), 21 * 21);
  EXPECT_NEAR(d.topology_left.distance(0, 1), (d.mf_left[1] - d.mf_left[0]).norm(), 1e-12);
  EXPECT_NEAR(d.topology_right.dx(2, 5), d.mf_right[5].x() - d.mf_right[2].x(), 1e-12);
}

TEST(Setup, RejectsBadInputNamingIt) {
  auto& f = fixture();
  SetupInput in = f.input();
  in.clicks[3] = Vec2(700, 20);
  auto r = runSetup(in, f.scene.rig());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("click 3"), std::string::npos) << r.message();
  in = f.input();
  cv::resize(in.init_right, in.init_right, cv::Size(320, 240));
  r = runSetup(in, f.scene.rig());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("initialization right frame is 320x240"), std::string::npos) << r.message();
  in = f.input();
  in.clicks.clear();
  EXPECT_FALSE(runSetup(in, f.scene.rig()).ok());
}

InitializationData& setupData() {
  static InitializationData d = [] {
    auto r = runSetup(fixture().input(), fixture().scene.rig());
    EXPECT_TRUE(r.ok());
    return r->data;
  }();
  return d;
}

TEST(ObjectDetection, FiresWithinOneFrameOfAllMfsWithin10PxOfTheirInitPositions) {
  auto& f = fixture();
  auto det = ObjectDetector::create(setupData());
  ASSERT_TRUE(det.ok()) << det.message();
  // The panel slides in along X (from CamL's side) and stops 2 cm past the init pose.
  int criterion = -1, detected = -1, k = 0;
  for (double dx = -0.30; dx <= 0.02 + 1e-9; dx += 0.004, ++k) {
    const auto fr = f.scene.render(test::SetupScene::arrivalPose(0.0, 0.0, dx));
    bool within = true;
    for (int i = 0; i < 10; ++i)
      within = within && (fr.mf_left[i] - f.init.mf_left[i]).norm() <= 10.0 &&
               (fr.mf_right[i] - f.init.mf_right[i]).norm() <= 10.0;
    if (within && criterion < 0) criterion = k;
    auto r = det->process(fr.left, fr.right);
    ASSERT_TRUE(r.ok()) << r.message();
    if (r->detected && detected < 0) detected = k;
  }
  std::printf("detection: frame %d, criterion frame %d (1 frame = 4 mm = ~1.5 px)\n", detected, criterion);
  ASSERT_GE(criterion, 0);
  ASSERT_GE(detected, 0);
  EXPECT_LE(std::abs(detected - criterion), 1);
}

TEST(ObjectDetection, DoesNotFireOnTheEmptySceneAndChecksFrames) {
  auto& f = fixture();
  auto det = ObjectDetector::create(setupData());
  ASSERT_TRUE(det.ok());
  auto r = det->process(f.scene.background(0), f.scene.background(1));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->detected);
  EXPECT_LT(r->left.confidence, 10);
  EXPECT_FALSE(r->right.processed);  // the arrival camera was not full
  cv::Mat small(240, 320, CV_8U, cv::Scalar(0));
  auto bad = det->process(small, f.init.right);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("left frame is 320x240"), std::string::npos) << bad.message();
  // The init frames themselves are detected, with every ratio ~1.
  auto same = det->process(f.init.left, f.init.right);
  ASSERT_TRUE(same.ok());
  EXPECT_TRUE(same->detected);
  for (double v : same->right.ratios) EXPECT_GT(v, 0.9);
}

TEST(ObjectDetection, ArrivalCameraIsConfigurable) {
  auto& f = fixture();
  DetectionOptions o;
  o.arrival_camera = View::Right;
  auto det = ObjectDetector::create(setupData(), o);
  ASSERT_TRUE(det.ok());
  auto r = det->process(f.scene.background(0), f.scene.background(1));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->right.processed);
  EXPECT_FALSE(r->left.processed);
}

// The arrival rule's frame period is the shortest interval between the frames processed so far,
// not the last one (object_detector.cpp): a dropped frame lengthens one interval, but the next
// frame still comes one period later. A turned, closer arrival (15 deg, 20 cm: no frame within
// 10 px, so the rule fires on the predicted closest approach) at 0.75 cm/s (the simulator's
// conveyor range is 0.5-2.2), frames every 2 s, the true closest approach t_min between two
// frames, 1.5 s after the one before it and 0.5 s before the next, and the frame before that one
// lost. With the 4 s gap as the period the frame 1.5 s early lies within half a period of the
// predicted minimum and fires; with the 2 s period it waits for the frame nearest t_min. The
// turned panel's consensus holds 4 of 10 MFs in CamL there, so the wait for a well-seen frame
// (arrival_min_matched_fraction 0.5) would hide the period: 0.3 here, the 3 MFs of a consensus.
TEST(ObjectDetection, ADroppedFrameDoesNotDoubleTheArrivalRulesFramePeriod) {
  auto& f = fixture();
  DetectionOptions o;
  o.arrival_min_matched_fraction = 0.3;
  auto det = ObjectDetector::create(setupData(), o);
  ASSERT_TRUE(det.ok()) << det.message();
  ASSERT_TRUE(det->options().arrival_rule);
  ArrivalDetector arrival(std::move(*det));
  constexpr double kSpeed = 0.0075;  // m/s
  const StereoRig& rig = f.scene.rig();
  const RigidTransform to_model = test::SetupScene::initPose().inverse();
  // Worst MF distance from its init position in either view with the panel at travel dx (truth).
  auto worstAt = [&](double dx) {
    const RigidTransform pose = test::SetupScene::arrivalPose(15.0, -0.20, dx);
    double worst = 0;
    for (int i = 0; i < 10; ++i) {
      const Vec3 X = pose.apply(to_model.apply(f.init.mf_3d.col(i)));
      worst = std::max({worst, (rig.left.project(rig.right_to_left.apply(X)) - f.init.mf_left[i]).norm(),
                        (rig.right.project(X) - f.init.mf_right[i]).norm()});
    }
    return worst;
  };
  double dx_min = 0, worst_min = 1e9;
  for (double dx = -0.1; dx <= 0.1; dx += 0.0005)
    if (worstAt(dx) < worst_min) { worst_min = worstAt(dx); dx_min = dx; }
  ASSERT_GT(worst_min, 10.0) << "the arrival must not meet the 10 px criterion (the rule would fire on it)";
  // Time 0 at the closest approach; the frame after the gap at -1.5 s, the nearest at +0.5 s.
  std::vector<double> times;
  for (int j = 8; j >= 2; --j) times.push_back(-1.5 - 2.0 * j);
  for (int j = 0; j <= 4; ++j) times.push_back(-1.5 + 2.0 * j);  // (-3.5 s is lost)
  double fired_t = std::nan("");
  for (double t : times) {
    const auto fr = f.scene.render(test::SetupScene::arrivalPose(15.0, -0.20, dx_min + kSpeed * t));
    auto d = arrival.process(fr.left, fr.right, 100.0 + t);
    ASSERT_TRUE(d.ok()) << d.message();
    std::printf("arrival t %+5.1f s: worst MF %5.1f px, %s%s\n", t, worstAt(dx_min + kSpeed * t),
                describeArrival(*d).c_str(), d->detected() ? "  FIRED" : "");
    if (d->detected() && std::isnan(fired_t)) fired_t = t;
  }
  EXPECT_DOUBLE_EQ(fired_t, 0.5) << "fired at t_min " << std::showpos << fired_t
                                 << " s; the frame nearest the closest approach is at t_min +0.5 s";
}

TEST(Reinitialization, MfsWithin06PxRmsOverTheArrivalGrid) {
  auto& f = fixture();
  const auto& init = setupData();
  double worst = 0.0;
  for (double theta : {-30.0, -15.0, 0.0, 15.0, 30.0})
    for (double dz : {-0.45, 0.0, 0.45}) {
      const auto fr = f.scene.render(test::SetupScene::arrivalPose(theta, dz, 0.03));
      auto r = reinitialize(init, f.scene.rig(), fr.left, fr.right);
      ASSERT_TRUE(r.ok()) << theta << " deg, " << dz << " m: " << r.message();
      ASSERT_EQ(r->mf_left.size(), 10u);
      const PointErrors el = pointErrors(r->mf_left, fr.mf_left), er = pointErrors(r->mf_right, fr.mf_right);
      std::printf("re-init theta %+5.1f dz %+5.2f: CamL %.3f px RMS (max %.3f), CamR %.3f px RMS (max %.3f)\n",
                  theta, dz, el.rms, el.max, er.rms, er.max);
      EXPECT_LE(el.rms, 0.6) << theta << " deg, " << dz << " m";
      EXPECT_LE(er.rms, 0.6) << theta << " deg, " << dz << " m";
      worst = std::max({worst, el.rms, er.rms});
    }
  std::printf("re-init worst RMS over the grid: %.3f px\n", worst);
}

TEST(Reinitialization, RejectsAFrameOfTheWrongSize) {
  cv::Mat small(100, 100, CV_8U, cv::Scalar(0));
  auto r = reinitialize(setupData(), fixture().scene.rig(), small, small);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("left frame is 100x100"), std::string::npos) << r.message();
}

TEST(InitializationFolder, RoundTripsAndReplacesAtomically) {
  const fs::path dir = fs::temp_directory_path() / ("pm_init_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path target = dir / "door";
  PanelTypeConfig cfg;
  cfg.detection.similarity_min = 0.55;
  ASSERT_TRUE(writeInitializationFolder(target.string(), setupData(), cfg).ok());
  auto back = readInitializationFolder(target.string());
  ASSERT_TRUE(back.ok()) << back.message();
  const auto& a = setupData();
  const auto& b = back->data;
  ASSERT_EQ(b.mfCount(), a.mfCount());
  for (int i = 0; i < a.mfCount(); ++i) {
    EXPECT_EQ(a.mf_left[i], b.mf_left[i]);
    EXPECT_EQ(a.mf_right[i], b.mf_right[i]);
    EXPECT_EQ(cv::countNonZero(a.patches_left[i] != b.patches_left[i]), 0);
    EXPECT_EQ(a.patch_rects_right[i], b.patch_rects_right[i]);
  }
  EXPECT_EQ((a.mf_3d - b.mf_3d).norm(), 0.0);
  EXPECT_EQ(cv::countNonZero(a.init_left != b.init_left), 0);
  EXPECT_DOUBLE_EQ(back->config.detection.similarity_min, 0.55);
  // Replace: the new content wins and no temporary folder is left behind.
  InitializationData d2 = a;
  d2.panel_type = "door-v2";
  ASSERT_TRUE(writeInitializationFolder(target.string(), d2, cfg).ok());
  EXPECT_EQ(readInitializationFolder(target.string())->data.panel_type, "door-v2");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) { (void)e; ++entries; }
  EXPECT_EQ(entries, 1);
  // Inconsistent data: refused, the stored folder is untouched.
  InitializationData bad = a;
  bad.mf_right.pop_back();
  EXPECT_FALSE(writeInitializationFolder(target.string(), bad, cfg).ok());
  EXPECT_EQ(readInitializationFolder(target.string())->data.panel_type, "door-v2");
  // A damaged folder: the error names the file.
  fs::remove(target / "patches" / "03_R.png");
  auto damaged = readInitializationFolder(target.string());
  ASSERT_FALSE(damaged.ok());
  EXPECT_NE(damaged.message().find("03_R.png"), std::string::npos) << damaged.message();
  fs::remove_all(dir);
}

// Rewrites a folder's initialization.json through `edit` (a folder from another build, a damaged one).
void editInitializationJson(const fs::path& folder, const std::function<void(nlohmann::json&)>& edit) {
  const fs::path p = folder / kInitializationFile;
  nlohmann::json j;
  std::ifstream(p) >> j;
  edit(j);
  std::ofstream(p) << j.dump(2);
}

// The optics' blur the set-up measured (optics_blur.h) gates re-initialization's corner model:
// it reads back bit for bit, a folder without it (older, or no fit passed) reads with none, and
// a damaged value is an error naming the file and the key.
TEST(InitializationFolder, StoresTheSetUpsMeasuredBlur) {
  const fs::path dir = fs::temp_directory_path() / ("pm_init_blur_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path target = dir / "door";
  InitializationData d = setupData();
  // The synthetic scene's set-up ran the corner model (on by default at set-up) and measured it.
  ASSERT_TRUE(d.setup_blur_sigma_px.has_value());
  d.setup_blur_sigma_px = 1.8900032785823715;
  ASSERT_TRUE(writeInitializationFolder(target.string(), d, PanelTypeConfig{}).ok());
  auto back = readInitializationFolder(target.string());
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_TRUE(back->data.setup_blur_sigma_px.has_value());
  EXPECT_EQ(*back->data.setup_blur_sigma_px, *d.setup_blur_sigma_px);
  editInitializationJson(target, [](nlohmann::json& j) { j.erase("setup_blur_sigma_px"); });
  auto without = readInitializationFolder(target.string());
  ASSERT_TRUE(without.ok()) << without.message();
  EXPECT_FALSE(without->data.setup_blur_sigma_px.has_value());
  for (const nlohmann::json& v : {nlohmann::json("1.8"), nlohmann::json(-0.5)}) {
    editInitializationJson(target, [&](nlohmann::json& j) { j["setup_blur_sigma_px"] = v; });
    auto bad = readInitializationFolder(target.string());
    ASSERT_FALSE(bad.ok()) << v.dump();
    EXPECT_NE(bad.message().find((target / kInitializationFile).string() + ": setup_blur_sigma_px"), std::string::npos)
        << bad.message();
  }
  fs::remove_all(dir);
}

// The re-initialization offset at the set-up pose (start_noise_estimate.h) is measured once by
// the set-up and stored with the folder: it must read back bit for bit (a track run adds exactly
// what the set-up measured), a folder written before it was stored must still give the same
// start noise (measured then, and the event says so), and a damaged value must be an error naming
// the file and the key.
TEST(InitializationFolder, StoresTheReinitOffsetOfTheSetUpPose) {
  const fs::path dir = fs::temp_directory_path() / ("pm_init_offset_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path target = dir / "door";
  const StereoRig& rig = fixture().scene.rig();
  InitializationData d = setupData();
  d.setup_reinit_offset = measureSetupReinitOffset(d, rig, ReinitializationOptions{});
  const SetupReinitOffset& o = *d.setup_reinit_offset;
  ASSERT_TRUE(o.failure.empty()) << o.failure;
  std::printf("synthetic door at the set-up pose: re-init - set-up %.4f px RMS per view axis, disparity %.4f px\n",
              o.view_px, o.disparity_px);
  // The door's MFs are interior corners that re-initialization refines as the set-up did, on the
  // same pixels here: every MF matched, and far below the 0.38 px floor it is added to.
  EXPECT_EQ(o.mfs, d.mfCount());
  EXPECT_LT(o.view_px, 0.1);
  EXPECT_GT(o.view_px + o.disparity_px, 0.0);  // a measurement, not the default zeros
  ASSERT_TRUE(writeInitializationFolder(target.string(), d, PanelTypeConfig{}).ok());
  auto back = readInitializationFolder(target.string());
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_TRUE(back->data.setup_reinit_offset.has_value());
  EXPECT_EQ(back->data.setup_reinit_offset->view_px, o.view_px);
  EXPECT_EQ(back->data.setup_reinit_offset->disparity_px, o.disparity_px);
  EXPECT_EQ(back->data.setup_reinit_offset->mfs, o.mfs);

  // The stored offset and one measured by the track run (a folder from before) set the same noise.
  FineSupervisionOptions from_store, measured;
  const SupervisionEvent es = applyStartNoiseFromSetup(back->data, rig, ReinitializationOptions{}, from_store);
  InitializationData old = back->data;
  old.setup_reinit_offset.reset();
  const SupervisionEvent em = applyStartNoiseFromSetup(old, rig, ReinitializationOptions{}, measured);
  EXPECT_EQ(from_store.start_fusion_start_view_sigma_px, measured.start_fusion_start_view_sigma_px);
  EXPECT_EQ(from_store.start_fusion_start_disparity_sigma_px, measured.start_fusion_start_disparity_sigma_px);
  EXPECT_GT(from_store.start_fusion_start_view_sigma_px, FineSupervisionOptions{}.start_fusion_start_view_sigma_px);
  EXPECT_NE(es.detail.find("(measured at set-up)"), std::string::npos) << es.detail;
  EXPECT_NE(em.detail.find("measured now"), std::string::npos) << em.detail;

  // A folder without the key reads, with the offset empty.
  editInitializationJson(target, [](nlohmann::json& j) { j.erase("setup_reinit_offset"); });
  auto without = readInitializationFolder(target.string());
  ASSERT_TRUE(without.ok()) << without.message();
  EXPECT_FALSE(without->data.setup_reinit_offset.has_value());

  // A failed measurement is stored as such, and a run keeps the floor with its reason.
  d.setup_reinit_offset = SetupReinitOffset{0.0, 0.0, 0, "start noise at the set-up pose: no MF matched"};
  ASSERT_TRUE(writeInitializationFolder(target.string(), d, PanelTypeConfig{}).ok());
  auto failed = readInitializationFolder(target.string());
  ASSERT_TRUE(failed.ok()) << failed.message();
  ASSERT_TRUE(failed->data.setup_reinit_offset.has_value());
  EXPECT_EQ(failed->data.setup_reinit_offset->failure, d.setup_reinit_offset->failure);
  FineSupervisionOptions kept;
  const SupervisionEvent ef = applyStartNoiseFromSetup(failed->data, rig, ReinitializationOptions{}, kept);
  EXPECT_EQ(kept.start_fusion_start_view_sigma_px, FineSupervisionOptions{}.start_fusion_start_view_sigma_px);
  EXPECT_NE(ef.detail.find("no MF matched; start noise kept"), std::string::npos) << ef.detail;

  // Damaged values: the error names the file and the key.
  const std::pair<const char*, std::function<void(nlohmann::json&)>> damage[] = {
      {"setup_reinit_offset.view_px", [](nlohmann::json& j) { j["setup_reinit_offset"] = {{"view_px", "0.02"}, {"disparity_px", 0.0}, {"mfs", 10}}; }},
      {"setup_reinit_offset.disparity_px", [](nlohmann::json& j) { j["setup_reinit_offset"] = {{"view_px", 0.02}, {"disparity_px", -1.0}, {"mfs", 10}}; }},
      {"setup_reinit_offset.mfs", [](nlohmann::json& j) { j["setup_reinit_offset"] = {{"view_px", 0.02}, {"disparity_px", 0.0}, {"mfs", 11}}; }},
      {"setup_reinit_offset.mfs", [](nlohmann::json& j) { j["setup_reinit_offset"] = {{"view_px", 0.02}, {"disparity_px", 0.0}}; }},
      {"setup_reinit_offset.failure", [](nlohmann::json& j) { j["setup_reinit_offset"] = {{"failure", 3}}; }},
      {"setup_reinit_offset: expected an object", [](nlohmann::json& j) { j["setup_reinit_offset"] = 0.02; }}};
  for (const auto& [key, edit] : damage) {
    editInitializationJson(target, edit);
    auto bad = readInitializationFolder(target.string());
    ASSERT_FALSE(bad.ok()) << key;
    EXPECT_NE(bad.message().find((target / kInitializationFile).string() + ": " + key), std::string::npos)
        << bad.message();
  }
  fs::remove_all(dir);
}

TEST(PanelTypeConfig, OverridesGivenKeysAndRejectsUnknownOnes) {
  auto c = panelTypeConfigFromJson(R"({"setup": {"stereo_lk": {"residual_max": 500}},
                                       "detection": {"arrival_camera": "right", "arrival_search_px": 20}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_DOUBLE_EQ(c->setup.stereo_lk.residual_max, 500.0);
  EXPECT_EQ(c->setup.stereo_lk.pyramid_levels, 7);  // untouched default
  EXPECT_EQ(c->detection.arrival_camera, View::Right);
  EXPECT_EQ(c->detection.arrival_search_px, 20);
  EXPECT_TRUE(c->detection.arrival_rule);  // untouched default
  auto round = panelTypeConfigFromJson(panelTypeConfigToJson(*c));
  ASSERT_TRUE(round.ok());
  EXPECT_DOUBLE_EQ(round->setup.stereo_lk.residual_max, 500.0);
  auto bad = panelTypeConfigFromJson(R"({"setup": {"stereo_lk": {"residual": 1}}})", "door.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("door.json"), std::string::npos);
  EXPECT_NE(bad.message().find("setup.stereo_lk.residual"), std::string::npos) << bad.message();
  EXPECT_FALSE(panelTypeConfigFromJson(R"({"detection": {"arrival_camera": "top"}})").ok());
  // The tracking block is checked at parse time too (a typo must fail the set-up, not a run).
  auto bad_tracking = panelTypeConfigFromJson(R"({"tracking": {"lk": {"residual": 1}}})", "door.json");
  ASSERT_FALSE(bad_tracking.ok());
  EXPECT_NE(bad_tracking.message().find("door.json"), std::string::npos) << bad_tracking.message();
  EXPECT_NE(bad_tracking.message().find("lk.residual"), std::string::npos) << bad_tracking.message();
  auto good_tracking = panelTypeConfigFromJson(R"({"tracking": {"lk": {"residual_gate": 300}}})");
  ASSERT_TRUE(good_tracking.ok()) << good_tracking.message();
}

TEST(DetectorComparison, ShiTomasiFindsTheMfCornersAndOcclusionsAreNotCounted) {
  auto& f = fixture();
  std::vector<ComparisonFrame> frames;
  for (double dx : {0.0, 0.01, 0.02, 0.03}) {
    const auto fr = f.scene.render(test::SetupScene::arrivalPose(5.0 * dx / 0.01, 0.0, dx));
    frames.push_back({fr.left, fr.mf_left, std::vector<bool>(10, true)});
  }
  frames[1].detectable[0] = frames[1].detectable[1] = false;  // "occluded": not counted
  frames.push_back({f.init.left, f.init.mf_left, std::vector<bool>(10, false)});  // nothing visible
  const auto scores = compareDetectors(frames);
  ASSERT_EQ(scores.size(), 5u);
  for (const auto& s : scores) {
    std::printf("P_s %-12s %6.2f%% (%ld of %ld), %.1f keypoints per ROI\n", featureDetectorName(s.detector),
                s.success_percentage, s.detected, s.detectable, s.mean_keypoints);
    EXPECT_EQ(s.frames, 4);
    EXPECT_EQ(s.detectable, 38);
    EXPECT_GE(s.success_percentage, 0.0);
    EXPECT_LE(s.success_percentage, 100.0);
  }
  // Every MF is a clean polygon corner: Shi-Tomasi (what the refinement uses) must find them.
  EXPECT_GE(scores[2].success_percentage, 90.0);
  // The measure is local: with the MF positions moved 30 px off the corners (onto flat panel),
  // Shi-Tomasi's P_s collapses.
  std::vector<ComparisonFrame> shifted = frames;
  for (auto& fr : shifted) for (auto& m : fr.mfs) m += Vec2(0, 30);
  EXPECT_LT(compareDetectors(shifted)[2].success_percentage, 40.0);
}

}  // namespace
}  // namespace pm

namespace pm {
namespace {

// Per-MF local search (mf_local_search.h): finds a shifted corner under a contrast change,
// rejects a flat window and one that leaves the image, and honours the position constraint.
// (The ambiguity rule is exercised by the synthetic grid: theta_Y -30, dz +45 picks a
// neighbouring corner 17 px away without it.)
TEST(MfLocalSearch, FindsTheShiftedCornerAndRejectsFlatOrOutsideWindows) {
  cv::Mat init(120, 160, CV_8U, cv::Scalar(60));
  cv::rectangle(init, cv::Rect(70, 50, 30, 30), cv::Scalar(200), cv::FILLED);  // corner at (70, 50)
  // Current frame: the square moved by (+5, -3) with a contrast change (shading).
  cv::Mat cur(120, 160, CV_8U, cv::Scalar(40));
  cv::rectangle(cur, cv::Rect(75, 47, 30, 30), cv::Scalar(230), cv::FILLED);
  const std::vector<Vec2> mfs{{70, 50}, {30, 30}, {3, 3}};
  const LocalMatches m = localSearch(init, cur, mfs, Mat3::Identity(), {});
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_TRUE(m.valid[0]);
  EXPECT_GT(m.score[0], 0.9);
  EXPECT_LT((m.points[0] - Vec2(75, 47)).norm(), 0.6) << m.points[0].transpose();
  EXPECT_FALSE(m.valid[1]) << "flat window, score " << m.score[1];
  EXPECT_FALSE(m.valid[2]) << "window leaves the image";
  // A constraint that forbids the true position: whatever is returned respects it.
  const LocalMatches c = localSearch(init, cur, {mfs[0]}, Mat3::Identity(), {},
                                     [](int, const Vec2& p) { return p.x() > 78; });
  if (c.valid[0]) {
    EXPECT_GT(c.points[0].x(), 77.5);
  }
  EXPECT_LT(c.score[0], m.score[0]);
}

}  // namespace
}  // namespace pm
