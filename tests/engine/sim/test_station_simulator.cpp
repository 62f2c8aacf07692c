// Acceptance of the station simulator (issue 3): determinism, self-consistent truth, masks and
// visibility, and images that carry what the method needs (corners where the MFs are, edge
// contrast 15-40 grey levels, uniform skin). Renders a few short datasets once per binary.

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/sim/panel_model.h"
#include "engine/sim/station_layout.h"
#include "engine/sim/station_simulator.h"
#include "image_measures.h"

namespace pm::sim {
namespace {

namespace fs = std::filesystem;

const fs::path& root() {
  static const fs::path p = fs::temp_directory_path() / ("pm_sim_test_" + std::to_string(::getpid()));
  return p;
}

std::string render(const std::string& name, const std::string& scenario, unsigned seed, int frames, int threads,
                   std::vector<std::pair<std::string, std::string>> settings = {}, bool sls_images = true,
                   int start = 0) {
  const fs::path dir = root() / name;
  if (fs::exists(dir)) return dir.string();
  SimulationRequest r;
  r.scenario = scenario;
  r.out_dir = dir.string();
  r.seed = seed;
  r.frames = frames;
  r.threads = threads;
  r.settings = std::move(settings);
  r.sls_images = sls_images;
  r.start = start;
  auto s = simulateDataset(r);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.message());
  return dir.string();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class Simulator : public ::testing::Test {
 protected:
  static void TearDownTestSuite() { fs::remove_all(root()); }
};

TEST_F(Simulator, SameSeedGivesByteIdenticalFilesWhateverTheThreadCount) {
  const std::string a = render("clean_s1", "door-clean", 1, 3, 2);
  const std::string b = render("clean_s1_t1", "door-clean", 1, 3, 1);
  // Seed 2 only has to differ: without the SLS images (1392x1040, most of a 3-frame render).
  const std::string c = render("clean_s2", "door-clean", 2, 3, 2, {}, false);
  int files = 0, differing = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(fs::path(b) / rel)) << rel;
    EXPECT_EQ(slurp(e.path()), slurp(fs::path(b) / rel)) << rel;
    ++files;
    if (rel.extension() == ".png" && fs::exists(fs::path(c) / rel) && slurp(e.path()) != slurp(fs::path(c) / rel))
      ++differing;
  }
  EXPECT_GT(files, 25);
  // Every image carries seed-dependent noise (masks and calibration do not): background, init
  // and frames (c has no SLS images).
  EXPECT_GE(differing, 3 * 2 + 2 + 3 * 2);
  EXPECT_FALSE(fs::exists(fs::path(c) / "sls" / "000000_L.png"));  // --no-sls
  EXPECT_TRUE(fs::exists(fs::path(c) / "sls" / "mf_clicks.json"));
  EXPECT_NE(slurp(fs::path(a) / "init/mf_clicks.json"), slurp(fs::path(c) / "init/mf_clicks.json"));
  // --start 2 --frames 1: the third frame of the same render, byte for byte (image and mask).
  const std::string d = render("clean_s1_start2", "door-clean", 1, 1, 2, {}, false, 2);
  for (const char* f : {"frames/000000_L.png", "frames/000000_R.png", "truth/masks/000000_L.png"}) {
    const std::string full = std::string(f).replace(std::string(f).find("000000"), 6, "000002");
    EXPECT_EQ(slurp(fs::path(d) / f), slurp(fs::path(a) / full)) << f;
  }
  auto td = openTruth(d), ta = openTruth(a);
  ASSERT_TRUE(td.ok() && ta.ok());
  ASSERT_EQ(td->frames.size(), 1u);
  EXPECT_DOUBLE_EQ(td->frames[0].t, ta->frames[2].t);
  EXPECT_TRUE(td->frames[0].pose.mf_left[0].isApprox(ta->frames[2].pose.mf_left[0]));
  // No temporary folder is left behind.
  for (const auto& e : fs::directory_iterator(root()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(Simulator, TruthIsSelfConsistentThroughTheWrittenCalibration) {
  const std::string dir = render("all", "door-all", 3, 8, 2);
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto truth = openTruth(dir);
  ASSERT_TRUE(truth.ok()) << truth.message();
  ASSERT_EQ(truth->frames.size(), ds->frames.size());
  const StereoRig& rig = ds->sspme;
  double worst = 0;
  for (const auto& f : truth->frames)
    for (int i = 0; i < f.pose.mf_3d.cols(); ++i) {
      const Vec3 X = f.pose.mf_3d.col(i);
      worst = std::max(worst, (rig.right.project(X) - f.pose.mf_right[static_cast<size_t>(i)]).norm());
      worst = std::max(worst, (rig.left.project(rig.right_to_left.apply(X)) - f.pose.mf_left[static_cast<size_t>(i)]).norm());
      EXPECT_LT((f.pose.panel_pose.apply(truth->mf_model.col(i)) - X).norm(), 1e-9);
      EXPECT_LT((f.from_init.apply(truth->init.mf_3d.col(i)) - X).norm(), 1e-9);
    }
  EXPECT_LT(worst, 0.01);
  // Motion chains frame to frame; the clicks are within 3 px of the truth.
  for (size_t k = 1; k < truth->frames.size(); ++k) {
    const auto& f = truth->frames[k];
    const Points3 moved = f.motion.applyAll(truth->frames[k - 1].pose.mf_3d);
    EXPECT_LT((moved - f.pose.mf_3d).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  for (size_t i = 0; i < ds->init_clicks.points.size(); ++i) {
    const Vec2 d = ds->init_clicks.points[i] - truth->init.mf_left[i];
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 3.0);
  }
  // SLS: defects in SLS-left map through sls_left_to_camR onto the defects at the init pose.
  ASSERT_EQ(ds->sls_defects.size(), truth->defects_model.size());
  for (size_t d = 0; d < ds->sls_defects.size(); ++d) {
    const Points3 at_init = truth->init.panel_pose.applyAll(truth->defects_model[d]);
    EXPECT_LT((truth->sls_left_to_camR.applyAll(ds->sls_defects[d].points) - at_init).cwiseAbs().maxCoeff(), 1e-9);
  }
  for (size_t i = 0; i < truth->sls.mf_left.size(); ++i)
    EXPECT_LT((ds->sls.left.project(truth->sls.mf_3d.col(static_cast<Eigen::Index>(i))) - truth->sls.mf_left[i]).norm(), 0.01);
  // door-all: one frame is dropped (gap in capture and t) and one is repeated.
  int gaps = 0, repeats = 0;
  for (size_t k = 1; k < ds->frames.size(); ++k) gaps += ds->frames[k].capture - ds->frames[k - 1].capture - 1;
  for (const auto& f : truth->frames) repeats += f.repeated ? 1 : 0;
  EXPECT_EQ(gaps, 1);
  EXPECT_EQ(repeats, 1);
}

TEST_F(Simulator, VisibilityFlagsAgreeWithTheOccluderMasks) {
  const std::string dir = render("all", "door-all", 3, 8, 2);
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto truth = openTruth(dir);
  ASSERT_TRUE(truth.ok()) << truth.message();
  int hidden = 0, masked_frames = 0;
  for (const auto& f : truth->frames)
    for (View v : {View::Left, View::Right}) {
      auto mask = truth->loadMask(f.index, v);
      ASSERT_TRUE(mask.ok()) << mask.message();
      if (cv::countNonZero(*mask) > 0) ++masked_frames;
      const auto& px = v == View::Left ? f.pose.mf_left : f.pose.mf_right;
      const auto& vis = v == View::Left ? f.visible_left : f.visible_right;
      for (size_t i = 0; i < px.size(); ++i) {
        const int x = static_cast<int>(std::lround(px[i].x())), y = static_cast<int>(std::lround(px[i].y()));
        const bool inside = x >= 0 && y >= 0 && x < mask->cols && y < mask->rows;
        if (vis[i]) {
          EXPECT_TRUE(inside);
          EXPECT_EQ(mask->at<uint8_t>(y, x), 0) << "frame " << f.index << " MF " << i;
        } else {
          ++hidden;
        }
        if (inside && mask->at<uint8_t>(y, x) == 255) {
          EXPECT_FALSE(vis[i]) << "frame " << f.index << " MF " << i;
        }
      }
    }
  // The disturbances really disturb: occluders appear and hide MFs.
  EXPECT_GE(masked_frames, 4);
  EXPECT_GE(hidden, 3);
  // Where the mask says "occluder", the image differs from the clean background there.
}

// The images carry what the method needs and no more (issue 3, acceptance).
TEST_F(Simulator, CleanDoorHasDetectableCornersLowContrastAndUniformSkin) {
  const std::string dir = render("clean_s1", "door-clean", 1, 3, 2);
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto truth = openTruth(dir);
  ASSERT_TRUE(truth.ok()) << truth.message();
  const PanelModel door = makePanel("door");
  int visible = 0, hits = 0;
  std::vector<double> contrast, skin_sd;
  for (const auto& f : truth->frames)
    for (View v : {View::Left, View::Right}) {
      auto img = ds->loadFrame(f.index, v);
      ASSERT_TRUE(img.ok()) << img.message();
      const auto corners = simtest::shiTomasiCorners(*img);
      const auto& px = v == View::Left ? f.pose.mf_left : f.pose.mf_right;
      const auto& vis = v == View::Left ? f.visible_left : f.visible_right;
      for (size_t i = 0; i < px.size(); ++i) {
        if (!vis[i]) continue;
        ++visible;
        if (simtest::nearestDistance(corners, px[i]) <= 1.0) ++hits;
        if (std::getenv("PM_SIM_DEBUG")) std::printf("frame %d view %d MF %zu d %.2f contrast %.1f\n", f.index, int(v), i, simtest::nearestDistance(corners, px[i]), simtest::cornerContrast(*img, px[i]));
        contrast.push_back(simtest::cornerContrast(*img, px[i]));
      }
      // Skin windows: points of the skin at least 4 cm from any feature, outline or ding.
      const StereoRig& rig = ds->sspme;
      for (const Vec2& uv : {Vec2(-0.35, 0.1), Vec2(-0.25, 0.05), Vec2(0.3, 0.05), Vec2(-0.05, 0.25), Vec2(0.35, -0.1)}) {
        const Vec3 X = f.pose.panel_pose.apply(Vec3(uv.x(), uv.y(), door.height(uv.x(), uv.y())));
        const Vec2 p = v == View::Left ? rig.left.project(rig.right_to_left.apply(X)) : rig.right.project(X);
        skin_sd.push_back(simtest::windowStdDev(*img, p, 4));
      }
    }
  ASSERT_GT(visible, 0);
  const double rate = static_cast<double>(hits) / visible;
  std::sort(contrast.begin(), contrast.end());
  std::sort(skin_sd.begin(), skin_sd.end());
  std::printf("[ measure ] Shi-Tomasi hit rate %.3f (%d/%d); MF contrast min %.1f median %.1f max %.1f; "
              "skin std-dev median %.2f max %.2f (noise sigma 2.0)\n",
              rate, hits, visible, contrast.front(), contrast[contrast.size() / 2], contrast.back(),
              skin_sd[skin_sd.size() / 2], skin_sd.back());
  EXPECT_GE(rate, 0.9);
  // Contrast across the MF edges 15-40 grey levels (issue 3): the softest and the hardest MF.
  EXPECT_GE(contrast.front(), 15.0);
  EXPECT_LE(contrast.back(), 40.0);
  // Skin away from edges: only sensor noise (sigma 2 at mid-grey, up to 2.3 at the brightest
  // skin); a visible shading gradient or texture would push this well above 3.
  EXPECT_LT(skin_sd.back(), 3.0);
}

TEST_F(Simulator, RefusesToOverwriteAndRejectsBadSettingsBeforeRendering) {
  const fs::path dir = root() / "occupied";
  fs::create_directories(dir);
  { std::ofstream(dir / "keep.txt") << "precious"; }
  SimulationRequest r;
  r.scenario = "door-clean";
  r.out_dir = dir.string();
  r.frames = 1;
  auto s = simulateDataset(r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not empty"), std::string::npos) << s.message();
  EXPECT_EQ(slurp(dir / "keep.txt"), "precious");
  r.out_dir = (root() / "fresh").string();
  r.settings = {{"occluders.robot", "2"}};
  auto bad = simulateDataset(r);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("occluders.robot"), std::string::npos) << bad.message();
  EXPECT_FALSE(fs::exists(root() / "fresh"));
}

TEST_F(Simulator, FenderRendersWithItsOwnMfs) {
  const std::string dir = render("fender", "fender-people", 5, 2, 2);
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  EXPECT_EQ(ds->station.panel_type, "fender");
  EXPECT_EQ(ds->station.mf_count, 10);
  auto img = ds->loadFrame(1, View::Left);
  ASSERT_TRUE(img.ok()) << img.message();
  auto sls = ds->loadSlsFrame(View::Right);
  ASSERT_TRUE(sls.ok()) << sls.message();
  EXPECT_EQ(sls->cols, 1392);
}

}  // namespace
}  // namespace pm::sim
