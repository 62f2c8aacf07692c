// The tracking controller on synthetic sequences (synthetic_scene.h), initialised from the known
// MF positions: isolates the tracker from set-up, detection and re-initialization.
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "engine/geometry/error_measures.h"
#include "engine/tracking/tracking_controller.h"
#include "synthetic_scene.h"

namespace pm {
namespace {

struct RunErrors {
  double max_2d_visible = 0, max_2d_hidden = 0, rmse_2d = 0;
  AxisErrors<3> e3d, motion_t;
  int min_mf_count = 1 << 30;
};

RunErrors run(test::SyntheticScene& scene, const TrackingOptions& options, int frames,
              const test::Occluder& occ = {}, double gain_step = 0.0) {
  test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0), 0, occ);
  auto ctl = TrackingController::create(scene.rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right},
                                        options);
  EXPECT_TRUE(ctl.ok()) << (ctl.ok() ? "" : ctl.message());
  RunErrors e;
  if (!ctl) return e;
  double sq = 0;
  long count = 0;
  Points3 est3(3, 0), tru3(3, 0), estT(3, 0), truT(3, 0);
  RigidTransform prev_pose = f0.pose;
  Vec3 prev_centroid = f0.mf_3d.rowwise().mean();
  for (int k = 1; k <= frames; ++k) {
    test::SceneFrame f = scene.render(test::SyntheticScene::poseAt(k), k, occ, 1.0 + gain_step * k);
    auto r = ctl->track(f.left, f.right);
    EXPECT_TRUE(r.ok());
    if (!r) return e;
    int present = 0;
    if (std::getenv("PM_DEBUG")) {
      std::printf("frame %d path %s lost %d/%d:", k, r->fine_path.c_str(), r->lk_lost_left, r->lk_lost_right);
      for (size_t i = 0; i < r->mf_left.size(); ++i)
        std::printf(" %.2f/%.2f%s", (r->mf_left[i] - f.mf_left[i]).norm(), (r->mf_right[i] - f.mf_right[i]).norm(), f.hidden_left[i] ? "h" : "");
      std::printf("\n");
      for (const auto& ev : r->events) if (ev.kind != "fine_reprojected") std::printf("   %s %s %d %s\n", ev.kind.c_str(), viewName(ev.view), ev.mf, ev.detail.c_str());
    }
    for (int v = 0; v < 2; ++v) {
      const auto& est = v == 0 ? r->mf_left : r->mf_right;
      const auto& tru = v == 0 ? f.mf_left : f.mf_right;
      const auto& hid = v == 0 ? f.hidden_left : f.hidden_right;
      for (size_t i = 0; i < est.size(); ++i) {
        if (!est[i].allFinite()) continue;
        const double d = (est[i] - tru[i]).norm();
        (hid[i] ? e.max_2d_hidden : e.max_2d_visible) =
            std::max(hid[i] ? e.max_2d_hidden : e.max_2d_visible, d);
        sq += d * d;
        ++count;
      }
    }
    for (int i = 0; i < scene.mfCount(); ++i)
      if (r->mf_left[size_t(i)].allFinite() && r->mf_right[size_t(i)].allFinite()) ++present;
    e.min_mf_count = std::min(e.min_mf_count, present);
    est3.conservativeResize(3, est3.cols() + r->mf_3d.cols());
    est3.rightCols(r->mf_3d.cols()) = r->mf_3d;
    tru3.conservativeResize(3, tru3.cols() + f.mf_3d.cols());
    tru3.rightCols(f.mf_3d.cols()) = f.mf_3d;
    // Inter-frame translation of the panel: where each motion moves the MF centroid.
    const RigidTransform truth_motion = f.pose * prev_pose.inverse();
    prev_pose = f.pose;
    const Vec3 c = prev_centroid;
    prev_centroid = f.mf_3d.rowwise().mean();
    estT.conservativeResize(3, estT.cols() + 1);
    estT.rightCols(1) = r->motion_valid ? Vec3(r->motion.apply(c) - c) : Vec3::Constant(1e9);
    truT.conservativeResize(3, truT.cols() + 1);
    truT.rightCols(1) = truth_motion.apply(c) - c;
  }
  e.rmse_2d = count ? std::sqrt(sq / double(count)) : 0;
  e.e3d = axisErrors<3>(est3, tru3);
  e.motion_t = axisErrors<3>(estT, truT);
  return e;
}

// Clean sequence: one LK step on a 20-30 grey-level corner under sigma 2 noise errs by ~0.2 px
// (issue 5); with the fine supervision bounding drift the run stays well within 1 px.
TEST(TrackingController, CleanSequenceStaysOnTheMfs) {
  test::SyntheticScene scene(1);
  const RunErrors e = run(scene, TrackingOptions{}, 8);
  EXPECT_EQ(e.min_mf_count, scene.mfCount());
  EXPECT_LT(e.rmse_2d, 0.4);
  EXPECT_LT(e.max_2d_visible, 1.2);
  // 0.3 px of disparity error is ~6 mm of depth at 3.1 m (issue 5); lateral ~1 mm per 0.4 px.
  EXPECT_LT(e.e3d.rmse.x(), 1.5e-3);
  EXPECT_LT(e.e3d.rmse.y(), 1.5e-3);
  EXPECT_LT(e.e3d.rmse.z(), 6e-3);
  EXPECT_LT(e.motion_t.rmse_norm, 3e-3);
}

// A global dimming of 6% per frame (to 52% at frame 8): with the brightness check of LK
// (lk.brightness_change, on by default) the tracker stays on the MFs as on a clean sequence, within
// the clean test's tolerances; LK on raw intensities alone follows the dimming.
TEST(TrackingController, BrightnessCheckFollowsTheMfsThroughADimming) {
  test::SyntheticScene a(1), b(1);
  // Raw intensities without any photometric model: the reference correction registers with a
  // gain and an offset too and would rescue raw LK here (1.5 px max with both-view matches).
  TrackingOptions raw_only;
  raw_only.lk.brightness_change = false;
  raw_only.reference.enabled = false;
  const RunErrors c = run(a, TrackingOptions{}, 8, {}, -0.06);
  const RunErrors raw = run(b, raw_only, 8, {}, -0.06);
  std::printf("dimming: brightness check 2D RMSE %.3f px (max %.3f), Z %.2f mm; raw %.3f px (max %.3f), Z %.2f mm\n",
              c.rmse_2d, c.max_2d_visible, 1e3 * c.e3d.rmse.z(), raw.rmse_2d, raw.max_2d_visible, 1e3 * raw.e3d.rmse.z());
  EXPECT_EQ(c.min_mf_count, a.mfCount());
  EXPECT_LT(c.rmse_2d, 0.4);
  EXPECT_LT(c.max_2d_visible, 1.2);
  EXPECT_LT(c.e3d.rmse.z(), 6e-3);
  // Raw intensities break LK's brightness constancy here (measured 8 px RMSE, 25 px max).
  EXPECT_GT(raw.max_2d_visible, 2.5) << "the dimming does not disturb raw LK: the test is too easy";
}

// An occluder crossing the MFs: supervision keeps every MF within a few px; plain LK loses MFs
// to the residual gate or follows the occluder.
TEST(TrackingController, OccluderIsBridgedBySupervisionButNotByPlainLk) {
  test::Occluder occ;
  occ.enabled = true;
  test::SyntheticScene a(2), b(2);
  const RunErrors sup = run(a, TrackingOptions{}, 8, occ);
  EXPECT_EQ(sup.min_mf_count, a.mfCount());
  EXPECT_LT(sup.max_2d_visible, 2.5);
  EXPECT_LT(sup.max_2d_hidden, 4.0);
  EXPECT_LT(sup.e3d.rmse.x(), 3e-3);
  EXPECT_LT(sup.e3d.rmse.z(), 10e-3);
  TrackingOptions plain;
  plain.supervision = false;
  const RunErrors lk = run(b, plain, 8, occ);
  EXPECT_TRUE(lk.min_mf_count < b.mfCount() || lk.max_2d_visible > 2.5)
      << "plain LK neither lost an MF nor erred > 2.5 px: the occluder test is too easy";
}

// The same occluder, which hides MFs in one view before the other (it is 25 px further right in
// CamL). A one-view position drives the fit only when LK tracked it in that view and the
// reference match confirms it: an MF re-emerging beside the occluder's edge matched ~1 px off
// (MFs 1 and 2 in CamL, frame 5), and fitted as a one-view MF that doubled the inter-frame
// translation error (seed 4: 1.9 -> 4.1 mm). So the run stays within the occluder test's bars
// and no worse than with both-view MFs only (10 %: the runs differ only in the frames with
// one-view MFs).
TEST(TrackingController, OneViewMfsUnderAnOccluderDoNotDegradeTheMotion) {
  test::Occluder occ;
  occ.enabled = true;
  TrackingOptions both_only;
  both_only.fine.fit_one_view_mfs = false;
  both_only.reference.one_view_matches = false;
  for (unsigned seed : {2u, 4u}) {
    test::SyntheticScene a(seed), b(seed);
    const RunErrors with = run(a, TrackingOptions{}, 8, occ);
    const RunErrors without = run(b, both_only, 8, occ);
    std::printf("seed %u: one-view MFs 2D max %.2f/%.2f px, Z %.2f mm, translation %.2f mm; both-view only %.2f/%.2f px, Z %.2f mm, translation %.2f mm\n",
                seed, with.max_2d_visible, with.max_2d_hidden, 1e3 * with.e3d.rmse.z(), 1e3 * with.motion_t.rmse_norm,
                without.max_2d_visible, without.max_2d_hidden, 1e3 * without.e3d.rmse.z(), 1e3 * without.motion_t.rmse_norm);
    EXPECT_EQ(with.min_mf_count, a.mfCount());
    EXPECT_LT(with.max_2d_visible, 2.5);
    EXPECT_LT(with.max_2d_hidden, 4.0);
    EXPECT_LT(with.e3d.rmse.z(), 10e-3);
    EXPECT_LT(with.motion_t.rmse_norm, 1.1 * without.motion_t.rmse_norm) << "seed " << seed;
    EXPECT_LT(with.e3d.rmse.z(), 1.1 * without.e3d.rmse.z()) << "seed " << seed;
  }
}

TEST(TrackingController, RejectsBadFramesWithoutChangingState) {
  test::SyntheticScene scene(3);
  test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  auto ctl = TrackingController::create(scene.rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right});
  ASSERT_TRUE(ctl.ok());
  const auto before = ctl->last().mf_left;
  cv::Mat small(100, 100, CV_8U, cv::Scalar(0));
  auto r = ctl->track(small, f0.right);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("100x100"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("640x480"), std::string::npos) << r.message();
  EXPECT_FALSE(ctl->track(cv::Mat(), f0.right).ok());
  EXPECT_EQ(ctl->last().mf_left, before);
  // Still tracks afterwards.
  test::SceneFrame f1 = scene.render(test::SyntheticScene::poseAt(1), 1);
  auto ok = ctl->track(f1.left, f1.right);
  ASSERT_TRUE(ok.ok());
  EXPECT_LT((ok->mf_left[0] - f1.mf_left[0]).norm(), 1.0);
}

TEST(TrackingController, RejectsTooFewOrMismatchedMfs) {
  test::SyntheticScene scene(4);
  test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  TrackingStart s{f0.left, f0.right, {f0.mf_left[0], f0.mf_left[1]}, {f0.mf_right[0], f0.mf_right[1]}};
  auto c = TrackingController::create(scene.rig(), s);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("at least 3"), std::string::npos);
  s.mf_left = f0.mf_left;
  s.mf_right = {f0.mf_right[0], f0.mf_right[1], f0.mf_right[2]};
  EXPECT_FALSE(TrackingController::create(scene.rig(), s).ok());
}

}  // namespace
}  // namespace pm
