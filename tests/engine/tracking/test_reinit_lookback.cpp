// Re-initialization on a frame whose pose the MFs do not pin down (issue 5, door-all seed 1:
// an occluder hid 6 MFs in CamR, the 4 MFs seen by both views were one column of the panel, and
// two wrong CamL matches on the occluder agreed with an 11 deg pose where the truth was 4 deg).
// Reproduced on a door-clean render: at the re-initialization frame both views see only the left
// column {0, 3, 4, 7} of the door; CamR loses the other six MFs under flat boxes, CamL loses MFs 1
// and 5, and MFs 2, 6, 8, 9 are replaced by "decoys" (their own corner pasted where a pose turned
// by kDecoyTurnDeg about the column would put them). Nothing seen in both views contradicts the
// decoys, so this frame alone cannot give the pose (re-initialized alone it is off by ~30 deg).
// The pipeline must notice that the pose is poorly determined (ReinitializationResult::
// stereo_pose_sigma_px), re-initialize on the previous, untouched frame and track to this one.
// PANELMARK_NO_LOOKBACK=1 turns the look-back off: the test then fails (MFs 6-40 px off).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/track_pipeline.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

namespace fs = std::filesystem;

constexpr int kFrame = 10;               // door-clean reaches its init position at frame 10
constexpr double kDecoyTurnDeg = 10.0;  // moves the far MFs by ~5-8 px, the column by < 1 px
// Issue 5 acceptance for disturbed scenarios: visible MFs <= 2.5 px, hidden MFs <= 4 px.
constexpr double kVisiblePx = 2.5;
constexpr double kHiddenPx = 4.0;

bool contains(const std::vector<int>& v, int i) { return std::find(v.begin(), v.end(), i) != v.end(); }

Vec2 projectLeft(const StereoRig& rig, const Vec3& x) { return rig.left.project(rig.right_to_left.apply(x)); }

// Flat grey box of 40x40 px (a person's sleeve) over each of `mfs`.
void hide(cv::Mat& img, const std::vector<Vec2>& at, const std::vector<int>& mfs) {
  for (int i : mfs) {
    const cv::Rect box(static_cast<int>(at[i].x()) - 20, static_cast<int>(at[i].y()) - 20, 40, 40);
    img(box & cv::Rect(0, 0, img.cols, img.rows)).setTo(90);
  }
}

// The MF's own 25x25 neighbourhood, copied from `from` to `to` after hiding the original.
void decoy(cv::Mat& img, const cv::Mat& original, const Vec2& from, const Vec2& to) {
  const int h = 12;
  const cv::Rect src(static_cast<int>(std::lround(from.x())) - h, static_cast<int>(std::lround(from.y())) - h, 2 * h + 1, 2 * h + 1);
  const Vec2 d = to - from;  // integer shift: the corner moves with the patch
  const cv::Rect dst = src + cv::Point(static_cast<int>(std::lround(d.x())), static_cast<int>(std::lround(d.y())));
  original(src).copyTo(img(dst));
}

struct Scene {
  std::string dir;
  std::optional<Truth> truth;
  std::vector<int> hidden_left{1, 2, 5, 6, 8, 9}, hidden_right{1, 2, 5, 6, 8, 9};
  std::vector<int> decoys{2, 6, 8, 9};  // counted as hidden: their own corner is covered
};

// Renders door-clean (11 frames), copies it and doctors frame kFrame as described above.
Scene makeScene() {
  Scene s;
  const std::string src = test::renderSim("pm_reinit_lookback", "door-clean", "door-clean", "", kFrame + 1);
  if (src.empty()) return s;
  const fs::path dir = fs::temp_directory_path() / ("pm_reinit_lookback_doctored_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(src, dir, fs::copy_options::recursive);
  auto ds = openDataset(dir.string());
  auto truth = openTruth(dir.string());
  if (!ds || !truth) return s;
  const TruthFrame& tf = truth->frames[kFrame];
  // The turned pose: the true one rotated about the vertical axis through the column's centroid.
  const std::vector<int> column{0, 3, 4, 7};
  Vec3 c = Vec3::Zero();
  for (int i : column) c += tf.pose.mf_3d.col(i);
  c /= static_cast<double>(column.size());
  const Mat3 R = Eigen::AngleAxisd(kDecoyTurnDeg * std::numbers::pi / 180.0, Vec3::UnitY()).toRotationMatrix();
  auto l = ds->loadFrame(kFrame, View::Left), r = ds->loadFrame(kFrame, View::Right);
  if (!l || !r) return s;
  const cv::Mat original = l->clone();
  cv::Mat left = l->clone(), right = r->clone();
  hide(left, tf.pose.mf_left, s.hidden_left);
  hide(right, tf.pose.mf_right, s.hidden_right);
  for (int i : s.decoys) {
    const Vec3 turned = R * (tf.pose.mf_3d.col(i) - c) + c;
    decoy(left, original, tf.pose.mf_left[i], projectLeft(ds->sspme, turned));
  }
  const fs::path frames = dir / "frames";
  if (!cv::imwrite((frames / frameFileName(kFrame, View::Left)).string(), left) ||
      !cv::imwrite((frames / frameFileName(kFrame, View::Right)).string(), right))
    return s;
  s.dir = dir.string();
  s.truth = std::move(*truth);
  return s;
}

TEST(ReinitializationLookBack, PoorlyDeterminedPoseIsTakenFromThePreviousFrame) {
  const Scene scene = makeScene();
  if (scene.dir.empty()) GTEST_SKIP() << "panelmark sim not available at " << test::panelmarkBinary();
  auto ds = openDataset(scene.dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  const ReinitializationOptions ro;

  // The mechanism: the doctored frame's pose is poorly determined by the MFs seen in both views,
  // the previous (untouched) frame's is not.
  auto l = ds->loadFrame(kFrame, View::Left), r = ds->loadFrame(kFrame, View::Right);
  auto pl = ds->loadFrame(kFrame - 1, View::Left), pr = ds->loadFrame(kFrame - 1, View::Right);
  ASSERT_TRUE(l.ok() && r.ok() && pl.ok() && pr.ok());
  auto here = reinitialize(*init, ds->sspme, *l, *r, ro);
  auto before = reinitialize(*init, ds->sspme, *pl, *pr, ro);
  ASSERT_TRUE(here.ok() && before.ok());
  std::printf("stereo pose sigma: doctored frame %.2f px, previous frame %.2f px (limit %.2f)\n",
              here->stereo_pose_sigma_px, before->stereo_pose_sigma_px, ro.max_stereo_pose_sigma_px);
  if (std::getenv("PANELMARK_REINIT_VERBOSE")) {
    const TruthFrame& t = scene.truth->frames[kFrame];
    for (int i = 0; i < init->mfCount(); ++i)
      std::printf("   frame %d alone: MF %d  L %.2f  R %.2f px%s%s\n", kFrame, i, (here->mf_left[i] - t.pose.mf_left[i]).norm(),
                  (here->mf_right[i] - t.pose.mf_right[i]).norm(), here->predicted_left[i] ? " predicted L" : "",
                  here->predicted_right[i] ? " predicted R" : "");
    for (const auto& e : here->events) std::printf("   event %s %s MF %d %s\n", e.kind.c_str(), viewName(e.view), e.mf, e.detail.c_str());
  }
  EXPECT_GT(here->stereo_pose_sigma_px, ro.max_stereo_pose_sigma_px);
  EXPECT_LE(before->stereo_pose_sigma_px, ro.max_stereo_pose_sigma_px);

  // The pipeline, forced to start at the doctored frame (detection is not what is tested here).
  TrackPipelineOptions po;
  po.start_frame = kFrame;
  // PANELMARK_NO_LOOKBACK=1: the pipeline without the look-back (to see this test fail).
  if (std::getenv("PANELMARK_NO_LOOKBACK")) po.reinitialization.previous_frame_fallback = false;
  auto run = runTrackPipeline(*ds, *init, po);
  ASSERT_TRUE(run.ok()) << run.message();
  const TrackFrameResult* f = nullptr;
  for (const auto& x : run->frames)
    if (x.index == kFrame) f = &x;
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->state, kStateReinit);
  bool looked_back = false;
  for (const auto& e : f->events) looked_back = looked_back || e.kind == "reinit_previous_frame";
  EXPECT_TRUE(looked_back) << "no reinit_previous_frame event at frame " << kFrame;
  const TruthFrame& tf = scene.truth->frames[kFrame];
  ASSERT_EQ(f->mf_left.size(), tf.pose.mf_left.size());
  for (int v = 0; v < 2; ++v) {
    const auto& got = v == 0 ? f->mf_left : f->mf_right;
    const auto& want = v == 0 ? tf.pose.mf_left : tf.pose.mf_right;
    const auto& hidden = v == 0 ? scene.hidden_left : scene.hidden_right;
    for (size_t i = 0; i < got.size(); ++i) {
      const double e = (got[i] - want[i]).norm();
      const bool h = contains(hidden, static_cast<int>(i));
      std::printf("  %s MF %zu %s %.2f px\n", v == 0 ? "CamL" : "CamR", i, h ? "hidden " : "visible", e);
      EXPECT_LE(e, h ? kHiddenPx : kVisiblePx) << (v == 0 ? "CamL" : "CamR") << " MF " << i;
    }
  }
  if (!std::getenv("PANELMARK_KEEP_DOCTORED")) fs::remove_all(scene.dir);
  else std::printf("doctored dataset kept in %s\n", scene.dir.c_str());
}

}  // namespace
}  // namespace pm
