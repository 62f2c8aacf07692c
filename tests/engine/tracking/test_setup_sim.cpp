// Acceptance of set-up, detection and re-initialization on the station simulator's datasets
// (issue 5): rendered by `panelmark sim` into a temporary folder (skipped when the binary has no
// `sim` command). Only the frames needed are rendered: the panel reaches its init position at
// frame 10 (t = 20 s at 0.5 Hz), so --frames 12.
// Re-initialization over the arrival range: corners + centre by default, the whole grid with
// PANELMARK_FULL_GRID=1; with some MFs hidden by an occluder.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <algorithm>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "db/store.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/object_detector.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/setup_controller.h"
#include "tests/engine/tracking/point_errors.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

using test::PointErrors;
using test::pointErrors;

namespace fs = std::filesystem;

std::string panelmark() { return test::panelmarkBinary(); }

// Renders door-clean with `sets` once per process; empty string when the simulator is unavailable.
std::string render(const std::string& name, const std::string& sets, int frames) {
  return test::renderSim("pm_setup_sim", name, "door-clean", sets, frames);
}

bool simAvailable() {
  const std::string cmd = panelmark() + " sim --list > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}


// PANELMARK_NO_STEREO_CORNERS=1 (diagnostics): set-up and re-initialization without the
// stereo-consistent corners (StereoCornerOptions, on by default): the previous default.
bool stereoCornersRequested() { return std::getenv("PANELMARK_NO_STEREO_CORNERS") == nullptr; }
Expected<InitializationData> setupFrom(const Dataset& ds) {
  SetupOptions o;
  o.stereo_corner.enabled = stereoCornersRequested();
  auto r = test::setupReportFromDataset(ds, o);
  if (!r) return r.error();
  return r->data;
}

class SimAcceptance : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!simAvailable()) GTEST_SKIP() << "panelmark sim not available at " << panelmark();
  }
};

TEST_F(SimAcceptance, DoorCleanSetupAndDetection) {
  const std::string dir = render("door-clean", "", 12);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto truth = openTruth(dir);
  ASSERT_TRUE(truth.ok()) << truth.message();
  auto init = setupFrom(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  const PointErrors el = pointErrors(init->mf_left, truth->init.mf_left), er = pointErrors(init->mf_right, truth->init.mf_right);
  std::printf("sim door-clean set-up: CamL %.3f px RMS (max %.3f), CamR %.3f px RMS (max %.3f)\n", el.rms,
              el.max, er.rms, er.max);
  // The simulator's MFs are the skin-level rims of 16-20 mm deep recesses; the recess wall seen
  // obliquely moves the intensity corner by up to ~1 px from the rim (docs/estimator.md), so
  // set-up is held to the click tolerance it must beat rather than to sub-pixel truth.
  // The simulator's wedge-shaped corners bias cornerSubPix by ~0.5 px (docs/simulator.md), so
  // set-up is held to 1.5 px RMS per view rather than to sub-pixel truth, and never worse than a
  // click (clicks err by up to 3 px) for any MF.
  EXPECT_LT(el.rms, 1.5);
  EXPECT_LT(er.rms, 1.5);
  EXPECT_LT(el.max, 3.0);
  EXPECT_LT(er.max, 3.0);

  auto det = ObjectDetector::create(*init);
  ASSERT_TRUE(det.ok()) << det.message();
  int detected = -1, criterion = -1;
  for (const auto& f : truth->frames) {
    if (f.index >= ds->frameCount()) break;
    bool within = true;
    for (int i = 0; i < init->mfCount(); ++i)
      within = within && (f.pose.mf_left[i] - truth->init.mf_left[i]).norm() <= 10.0 &&
               (f.pose.mf_right[i] - truth->init.mf_right[i]).norm() <= 10.0;
    if (within && criterion < 0) criterion = f.index;
    auto l = ds->loadFrame(f.index, View::Left), r = ds->loadFrame(f.index, View::Right);
    ASSERT_TRUE(l.ok() && r.ok());
    auto d = det->process(*l, *r);
    ASSERT_TRUE(d.ok()) << d.message();
    std::printf("  frame %2d: CamL confidence %2d%s\n", f.index, d->left.confidence,
                d->detected ? "  DETECTED" : "");
    if (d->detected && detected < 0) detected = f.index;
  }
  std::printf("sim door-clean detection: frame %d, criterion frame %d\n", detected, criterion);
  ASSERT_GE(criterion, 0);
  ASSERT_GE(detected, 0);
  EXPECT_LE(std::abs(detected - criterion), 1);
}

int run(const std::string& args) {
  const int rc = std::system((panelmark() + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_F(SimAcceptance, SetupCommandWritesThePanelTypeAndRejectsBadInput) {
  const std::string dir = render("door-clean", "", 12);
  ASSERT_FALSE(dir.empty());
  const fs::path store = fs::path(dir).parent_path() / "store";
  fs::remove_all(store);
  const std::string base = "setup --store " + store.string() + " --dataset " + dir + " --panel-type door";
  ASSERT_EQ(run(base + " --json " + (store.parent_path() / "setup.json").string()), 0);
  EXPECT_TRUE(fs::exists(store / "panelmark.db"));
  // The store's record says which initialization folder the panel type uses.
  auto folderOf = [&]() -> std::string {
    auto st = db::Store::open(store.string(), db::OpenMode::ReadOnly);
    if (!st) return "";
    auto rec = st->panelType("door");
    return rec && *rec ? st->resolve((*rec)->init_folder) : "";
  };
  const std::string first_folder = folderOf();
  auto folder = readInitializationFolder(first_folder);
  ASSERT_TRUE(folder.ok()) << folder.message();
  EXPECT_EQ(folder->data.mfCount(), 10);
  // Bad input: exit 1 (runtime) or 2 (usage); the stored panel type survives every failure.
  EXPECT_EQ(run(base + " --clicks /nonexistent/clicks.json"), 1);
  EXPECT_EQ(run("setup --store " + store.string() + " --dataset " + dir + " --panel-type ../x"), 2);
  EXPECT_EQ(run("setup --store " + store.string() + " --dataset /nonexistent --panel-type door"), 1);
  const fs::path bad = store.parent_path() / "bad_clicks.json";
  { std::ofstream(bad) << R"({"format":"panelmark-clicks","format_version":1,"image":"000000_L.png","clicks":[[10,10],[900,20],[30,40]]})"; }
  EXPECT_EQ(run(base + " --clicks " + bad.string()), 1);
  EXPECT_EQ(folderOf(), first_folder);  // no failed set-up switched the panel type
  auto again = readInitializationFolder(first_folder);
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(again->data.mf_left, folder->data.mf_left);
  // The detector comparison on the same sequence: one row per detector, P_s in [0, 100].
  EXPECT_EQ(run("detectors --dataset " + dir + " --json " + (store.parent_path() / "det.json").string()), 0);
}

// Tolerances of the simulator re-init check (issue 5: MF 2D error <= 0.6 px RMS over the arrival
// grid). Re-initialization ends with the set-up's corner refinement (cornerSubPix, then the
// stereo-consistent corners, on by default), so at theta_Y = 0, dz = 0 (no motion at all) the
// re-init error IS the set-up's. The grid is held to the issue's 0.6 px flat (before the stereo
// corners cornerSubPix's ~0.5 px bias on the bevelled corners took it to 0.66 px, and the bar was
// the set-up's error plus 0.15 px). The occluded case keeps that allowance (kReinitOverSetupPx):
// its predicted MFs carry the set-up's 3D error. Before refinement the registration must bring
// every MF within the refinement's reach (its 9x9 window: 4.5 px) and within 2 px RMS.
constexpr double kReinitAcceptancePx = 0.6;
constexpr double kReinitOverSetupPx = 0.15;
constexpr double kRegistrationRmsPx = 2.0;

struct Arrival {
  std::optional<Dataset> ds;
  std::optional<Truth> truth;
  std::optional<InitializationData> init;
  PointErrors setup_left, setup_right;
};

// Re-initialization runs on the frame where the conveyor is at the init position: trigger 10
// (t = 20 s at 0.5 Hz). Only that trigger is rendered (--start 10 --frames 1: the same images as
// frame 10 of a render from trigger 0; set-up needs only the init and background frames), a
// quarter of the 11-frame render's CPU time.
constexpr int kInitTrigger = 10;

Arrival arrival(double yaw, double dz_cm, const std::string& name) {
  char sets[128];
  std::snprintf(sets, sizeof sets, "--start %d --set panel.yaw_deg=%g --set panel.offset_z_cm=%g", kInitTrigger, yaw,
                dz_cm);
  Arrival a;
  const std::string dir = render(name + "_start10", sets, 1);
  if (dir.empty()) return a;
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  if (!ds || !truth) return a;
  auto init = setupFrom(*ds);
  if (!init) return a;
  a.setup_left = pointErrors(init->mf_left, truth->init.mf_left);
  a.setup_right = pointErrors(init->mf_right, truth->init.mf_right);
  a.ds = std::move(*ds);
  a.truth = std::move(*truth);
  a.init = std::move(*init);
  return a;
}

void reinitAt(double yaw, double dz_cm, double* worst) {
  char name[64];
  std::snprintf(name, sizeof name, "yaw%+.0f_dz%+.0f", yaw, dz_cm);
  Arrival a = arrival(yaw, dz_cm, name);
  ASSERT_TRUE(a.init.has_value()) << name << ": render, dataset or set-up failed";
  const Dataset& ds = *a.ds;
  const InitializationData& init = *a.init;
  // Re-initialize at the frame where the conveyor is at the init position (trigger 10, the
  // dataset's frame 0) and measure the error both against truth and against the init MFs mapped
  // by truth's motion (the latter cancels the set-up's own offset from truth).
  const int k = 0;
  auto l = ds.loadFrame(k, View::Left), r = ds.loadFrame(k, View::Right);
  ASSERT_TRUE(l.ok() && r.ok());
  // PANELMARK_REINIT_BASELINE=1: the pipeline without the per-MF local search (LK from the
  // warped init frame); PANELMARK_REINIT_GATE=1: the per-view gate instead of the rigid
  // consensus and the whole-region search instead of the per-MF vote (the previous default).
  ReinitializationOptions opt;
  if (std::getenv("PANELMARK_REINIT_BASELINE")) opt.local_search = false;
  if (std::getenv("PANELMARK_REINIT_EPIPOLAR_BAND")) opt.local_epipolar_band = true;
  if (std::getenv("PANELMARK_REINIT_GATE")) opt.rigid_consensus = opt.vote_search = false;
  // PANELMARK_REINIT_EDGES=1: the re-initialization's corner refinement with the (off by
  // default) edge-intersection correction, to see the registration without cornerSubPix's bias.
  if (std::getenv("PANELMARK_REINIT_EDGES")) opt.refinement.edge_intersection.enabled = true;
  opt.stereo_corner.enabled = stereoCornersRequested();
  // PANELMARK_REINIT_FUSION=1: with the set-up depth fusion (setup_depth_fusion.h, off by default).
  if (std::getenv("PANELMARK_REINIT_FUSION")) opt.setup_depth_fusion = true;
  auto re = reinitialize(init, ds.sspme, *l, *r, opt);
  ASSERT_TRUE(re.ok()) << name << ": " << re.message();
  const auto& tf = a.truth->frames[k];
  const PointErrors el = pointErrors(re->mf_left, tf.pose.mf_left), er = pointErrors(re->mf_right, tf.pose.mf_right);
  const PointErrors gl = pointErrors(re->registered_left, tf.pose.mf_left), gr = pointErrors(re->registered_right, tf.pose.mf_right);
  // Where the set-up's MFs go under the true init -> frame motion (their own 3D, exact motion).
  std::vector<Vec2> pl, pr;
  for (int i = 0; i < init.mfCount(); ++i) {
    const Vec3 X = tf.from_init.apply(init.mf_3d.col(i));
    pl.push_back(ds.sspme.left.project(ds.sspme.right_to_left.apply(X)));
    pr.push_back(ds.sspme.right.project(X));
  }
  const PointErrors cl = pointErrors(re->mf_left, pl), cr = pointErrors(re->mf_right, pr);
  std::printf("sim re-init %-14s: vs truth CamL %.3f (max %.3f) CamR %.3f (max %.3f) px RMS; set-up CamL "
              "%.3f CamR %.3f; registration CamL %.2f (max %.2f) CamR %.2f (max %.2f); vs moved set-up MFs "
              "CamL %.3f CamR %.3f\n",
              name, el.rms, el.max, er.rms, er.max, a.setup_left.rms, a.setup_right.rms, gl.rms, gl.max,
              gr.rms, gr.max, cl.rms, cr.rms);
  if (std::getenv("PANELMARK_REINIT_VERBOSE")) {
    for (int i = 0; i < init.mfCount(); ++i) {
      const Vec2 hl = (re->homography_left * init.mf_left[i].homogeneous()).hnormalized();
      const Vec2 hr = (re->homography_right * init.mf_right[i].homogeneous()).hnormalized();
      std::printf("   MF %d  L: H %5.2f reg %5.2f fin %5.2f   R: H %5.2f reg %5.2f fin %5.2f\n", i,
                  (hl - tf.pose.mf_left[i]).norm(), (re->registered_left[i] - tf.pose.mf_left[i]).norm(),
                  (re->mf_left[i] - tf.pose.mf_left[i]).norm(), (hr - tf.pose.mf_right[i]).norm(),
                  (re->registered_right[i] - tf.pose.mf_right[i]).norm(),
                  (re->mf_right[i] - tf.pose.mf_right[i]).norm());
    }
    for (const auto& e : re->events)
      std::printf("   event %s %s MF %d %s\n", e.kind.c_str(), viewName(e.view), e.mf, e.detail.c_str());
  }
  *worst = std::max({*worst, el.rms, er.rms});
  // Issue 5's bar, flat: the stereo-consistent corners (on by default) bring set-up and
  // re-initialization to ~0.2-0.35 px RMS, so the set-up no longer needs an allowance.
  EXPECT_LE(el.rms, kReinitAcceptancePx) << name << " CamL vs truth";
  EXPECT_LE(er.rms, kReinitAcceptancePx) << name << " CamR vs truth";
  EXPECT_LE(gl.rms, kRegistrationRmsPx) << name << " CamL registration";
  EXPECT_LE(gr.rms, kRegistrationRmsPx) << name << " CamR registration";
  EXPECT_LE(gl.max, opt.refinement.window_px / 2.0) << name << " CamL registration";
  EXPECT_LE(gr.max, opt.refinement.window_px / 2.0) << name << " CamR registration";
  for (int i = 0; i < init.mfCount(); ++i)
    EXPECT_FALSE(re->predicted_left[i] || re->predicted_right[i]) << name << ": MF " << i << " is fully visible";
}

// Default: the four corners of the arrival range and its centre (5 one-frame datasets, ~7 s of
// CPU each to render); PANELMARK_FULL_GRID=1: the whole theta_Y x dz grid (15 datasets, a few minutes).
TEST_F(SimAcceptance, ReinitializationOverTheArrivalRange) {
  double worst = 0.0;
  // PANELMARK_REINIT_ONLY="yaw,dz" (diagnostics): that one arrival only.
  if (const char* only = std::getenv("PANELMARK_REINIT_ONLY")) {
    double yaw = 0, dz = 0;
    ASSERT_EQ(std::sscanf(only, "%lf,%lf", &yaw, &dz), 2) << "PANELMARK_REINIT_ONLY=" << only;
    reinitAt(yaw, dz, &worst);
  } else if (std::getenv("PANELMARK_FULL_GRID")) {
    for (double yaw : {-30.0, -15.0, 0.0, 15.0, 30.0})
      for (double dz : {-45.0, 0.0, 45.0}) reinitAt(yaw, dz, &worst);
  } else {
    for (const auto& [yaw, dz] : {std::pair{-30.0, -45.0}, std::pair{-30.0, 45.0}, std::pair{0.0, 0.0},
                                  std::pair{30.0, -45.0}, std::pair{30.0, 45.0}})
      reinitAt(yaw, dz, &worst);
  }
  std::printf("sim re-init worst RMS vs truth: %.3f px\n", worst);
}

// An occluder over part of the panel (door-robot's arm: dark, with bright edges, over several
// MFs, a different set in each view): the visible MFs must still be found, the covered ones
// placed from them (flagged "predicted") within the issue's 4 px for hidden MFs, and no
// occluder edge may be taken for an MF.
TEST_F(SimAcceptance, ReinitializationWithMfsHidden) {
  Arrival a = arrival(15.0, 0.0, "yaw+15_dz+0");
  ASSERT_TRUE(a.init.has_value()) << "render, dataset or set-up failed";
  const InitializationData& init = *a.init;
  const int k = 0;  // trigger 10, the init position
  auto l = a.ds->loadFrame(k, View::Left), r = a.ds->loadFrame(k, View::Right);
  ASSERT_TRUE(l.ok() && r.ok());
  const auto& tf = a.truth->frames[k];
  const int n = init.mfCount();
  ASSERT_GE(n, 8);
  // Hide MFs {0, 1, 2} in CamL and {2, 3} in CamR behind a bar 40 px wide around each MF.
  const std::vector<int> hide_l{0, 1, 2}, hide_r{2, 3};
  auto occlude = [](cv::Mat img, const std::vector<Vec2>& mfs, const std::vector<int>& which) {
    img = img.clone();
    for (int i : which) {
      const cv::Point c(static_cast<int>(mfs[i].x()), static_cast<int>(mfs[i].y()));
      const cv::Rect box(c.x - 20, c.y - 20, 40, 40);
      img(box & cv::Rect(0, 0, img.cols, img.rows)).setTo(40);
      cv::rectangle(img, box, cv::Scalar(200), 2);  // bright, corner-rich rim
      cv::line(img, c + cv::Point(-20, 6), c + cv::Point(20, 6), cv::Scalar(180), 2);
    }
    return img;
  };
  const cv::Mat left = occlude(*l, tf.pose.mf_left, hide_l), right = occlude(*r, tf.pose.mf_right, hide_r);
  auto re = reinitialize(init, a.ds->sspme, left, right);
  ASSERT_TRUE(re.ok()) << re.message();
  if (std::getenv("PANELMARK_REINIT_VERBOSE"))
    for (const auto& e : re->events)
      std::printf("   event %s %s MF %d %s\n", e.kind.c_str(), viewName(e.view), e.mf, e.detail.c_str());
  const ReinitializationOptions opt;
  auto hidden = [](const std::vector<int>& v, int i) { return std::find(v.begin(), v.end(), i) != v.end(); };
  for (int v = 0; v < 2; ++v) {
    const auto& got = v == 0 ? re->mf_left : re->mf_right;
    const auto& want = v == 0 ? tf.pose.mf_left : tf.pose.mf_right;
    const auto& pred = v == 0 ? re->predicted_left : re->predicted_right;
    const auto& hide = v == 0 ? hide_l : hide_r;
    const PointErrors setup = v == 0 ? a.setup_left : a.setup_right;
    std::vector<Vec2> vis_got, vis_want;
    for (int i = 0; i < n; ++i) {
      const double e = (got[i] - want[i]).norm();
      std::printf("  occluded re-init %s MF %d: %s %.2f px%s\n", v == 0 ? "CamL" : "CamR", i,
                  hidden(hide, i) ? "hidden " : "visible", e, pred[i] ? " (predicted)" : "");
      if (hidden(hide, i)) {
        EXPECT_TRUE(pred[i]) << "MF " << i << " is hidden in view " << v;
        EXPECT_LE(e, 4.0) << "hidden MF " << i << " view " << v;  // issue 5: hidden MFs <= 4 px
      } else {
        vis_got.push_back(got[i]);
        vis_want.push_back(want[i]);
        // A visible MF may be predicted only if its match was rejected; it stays near truth.
        EXPECT_LE(e, opt.refinement_max_shift_px) << "visible MF " << i << " view " << v;
      }
    }
    const PointErrors ev = pointErrors(vis_got, vis_want);
    std::printf("occluded re-init %s: visible MFs %.3f px RMS (max %.3f), set-up %.3f\n", v == 0 ? "CamL" : "CamR",
                ev.rms, ev.max, setup.rms);
    EXPECT_LE(ev.rms, std::max(kReinitAcceptancePx, setup.rms + kReinitOverSetupPx));
  }
}

}  // namespace
}  // namespace pm
