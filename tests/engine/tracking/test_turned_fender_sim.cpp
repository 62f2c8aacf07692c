// The fender arriving turned like door-rotated (25 deg from its set-up pose), seed 12, 11 frames
// of the station simulator (its closest approach is frame 9, 18 px worst MF; frame 10 is as near).
//  - Object detection's arrival rule fires within one frame of the closest approach although the
//    trajectory fit fails at the nearest frame (object_detector.cpp).
//  - The start-model fusion's start-frame noise per panel type (start_noise_estimate.h),
//    re-initialized at frame 9. The fender's MFs are fitted at set-up
// by the hole and silhouette models, which re-initialization does not run; with the door's start
// noise (0.38 px per view, 0.36 disparity) the fusion took its start MFs for better than the
// set-up cloud and MF 8 (a hole) started 2.8 / 3.0 px off in CamL / CamR. Re-initialized at the
// set-up pose, the fender's MFs differ from the set-up's by ~1 px RMS per axis (the door's: 0.02),
// so its start noise is ~1.1 px and the set-up cloud stays the model. Since re-initialization
// refines each MF as the set-up does (ReinitializationOptions::refine_by_setup_kind,
// test_turned_fender_reinit_sim) the fender's offset is ~0 px as well: the start noise stays the
// door's floor and the start-frame bar below is met by the re-initialization itself.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/start_noise_estimate.h"
#include "engine/tracking/track_pipeline.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

struct StartErrors {
  double max_px = 0.0;
  bool event = false;
};

StartErrors startErrors(const Dataset& ds, const Truth& truth, const InitializationData& init, bool from_setup,
                        int start) {
  TrackPipelineOptions o;
  o.start_frame = start;
  o.tracking.fine.start_fusion_noise_from_setup = from_setup;
  auto run = runTrackPipeline(ds, init, o);
  StartErrors out;
  EXPECT_TRUE(run.ok()) << run.message();
  if (!run.ok()) return out;
  for (const TrackFrameResult& f : run->frames) {
    if (f.state != kStateReinit) continue;
    const TruthFrame& t = truth.frames[size_t(f.index)];
    for (size_t i = 0; i < f.mf_left.size(); ++i)
      out.max_px = std::max({out.max_px, (f.mf_left[i] - t.pose.mf_left[i]).norm(), (f.mf_right[i] - t.pose.mf_right[i]).norm()});
    for (const auto& e : f.events) out.event = out.event || e.kind == "start_noise";
  }
  return out;
}

std::string turnedFender() {
  return test::renderSim("pm_turned_fender", "fender_rotated_s12", "door-rotated", "--seed 12 --set panel.type=fender", 11);
}

// What every test here opens: a render, its truth and its set-up (once per render and process).
struct SimCase {
  Dataset ds;
  Truth truth;
  InitializationData init;
};
const Expected<SimCase>& simCase(const std::string& dir) {
  static std::map<std::string, Expected<SimCase>> opened;
  if (auto it = opened.find(dir); it != opened.end()) return it->second;
  auto open = [&]() -> Expected<SimCase> {
    if (dir.empty()) return makeError("the simulator did not render");
    auto ds = openDataset(dir);
    if (!ds) return ds.error();
    auto truth = openTruth(dir);
    if (!truth) return truth.error();
    auto init = test::setupFromDataset(*ds);
    if (!init) return makeError(dir + ": set-up: " + init.message());
    return SimCase{std::move(*ds), std::move(*truth), std::move(*init)};
  };
  return opened.emplace(dir, open()).first->second;
}

// The CamL trajectory fit over frames 7-9 predicts the minimum at 19.98 s (+-0.25 s), so frame 9
// waits for frame 10 (20 s); frame 10's offsets (the silhouette MFs' windows hold background,
// whose ZNCC peaks lag the panel's) raise that fit's residual scale to 2.7 px, past the
// consensus tolerance, and no minimum is predicted there. Without firing on the previous frame's
// prediction the rule waited until the panel left the window (frame 13, 3 frames late; the
// re-initialization there lost the panel: 35 px RMS). Bar: within one frame of the closest
// approach (issue 5's detection bar where no frame has every MF within 10 px).
TEST(TurnedFenderSim, DetectionFiresWithinOneFrameOfTheClosestApproach) {
  const auto& c = simCase(turnedFender());
  ASSERT_TRUE(c.ok()) << c.message();
  const Dataset* ds = &c->ds;
  const Truth* truth = &c->truth;
  const InitializationData* init = &c->init;
  int closest = -1;
  double closest_px = 1e9;
  for (const TruthFrame& f : truth->frames) {
    double w = 0.0;
    for (size_t i = 0; i < f.pose.mf_left.size(); ++i)
      w = std::max({w, (f.pose.mf_left[i] - truth->init.mf_left[i]).norm(), (f.pose.mf_right[i] - truth->init.mf_right[i]).norm()});
    if (w < closest_px) closest_px = w, closest = f.index;
  }
  ASSERT_GT(closest_px, 10.0) << "the render now has a criterion frame: this test no longer covers the arrival rule";
  auto run = runTrackPipeline(*ds, *init, TrackPipelineOptions{});
  ASSERT_TRUE(run.ok()) << run.message();
  std::printf("[ measure ] turned fender: closest approach frame %d (%.1f px), detected at %d\n", closest, closest_px,
              run->detected_frame.value_or(-1));
  ASSERT_TRUE(run->detected_frame.has_value());
  EXPECT_LE(std::abs(*run->detected_frame - closest), 1);
}

TEST(TurnedFenderSim, TurnedFenderKeepsItsSetUpCloudAsTheModel) {
  const auto& c = simCase(turnedFender());
  ASSERT_TRUE(c.ok()) << c.message();
  const Dataset* ds = &c->ds;
  const Truth* truth = &c->truth;
  const InitializationData* init = &c->init;

  const FineSupervisionOptions fo;
  const StereoPointNoise door{fo.start_fusion_start_view_sigma_px, fo.start_fusion_start_disparity_sigma_px};
  auto est = estimateStartNoiseAtSetupPose(*init, ds->sspme, ReinitializationOptions{}, door);
  ASSERT_TRUE(est.ok()) << est.message();
  std::printf("[ measure ] fender at the set-up pose: re-init - set-up %.2f px RMS per view axis, disparity %.2f px (%d MFs)\n",
              est->offset_view_px, est->offset_disparity_px, est->mfs);
  EXPECT_GE(est->noise.view_sigma_px, door.view_sigma_px);
  EXPECT_GE(est->noise.disparity_sigma_px, door.disparity_sigma_px);

  constexpr int kStart = 9;
  const StartErrors on = startErrors(*ds, *truth, *init, true, kStart);
  const StartErrors off = startErrors(*ds, *truth, *init, false, kStart);
  std::printf("[ measure ] turned fender, start frame %d: MF max error %.2f px (with the door's start noise %.2f px)\n",
              kStart, on.max_px, off.max_px);
  EXPECT_TRUE(on.event);
  EXPECT_FALSE(off.event);
  // Issue 5's bar for visible MFs of the disturbed scenarios (every MF is visible here).
  EXPECT_LE(on.max_px, 2.5);
}

// The door's MFs are refined by re-initialization as by the set-up: at the set-up pose the two
// agree to a few hundredths of a pixel, so the door keeps its measured start noise.
TEST(TurnedFenderSim, DoorKeepsItsStartNoise) {
  const auto& c = simCase(test::renderSim("pm_turned_fender", "door_clean", "door-clean", "", 1));
  ASSERT_TRUE(c.ok()) << c.message();
  const Dataset* ds = &c->ds;
  const InitializationData* init = &c->init;
  const FineSupervisionOptions fo;
  const StereoPointNoise door{fo.start_fusion_start_view_sigma_px, fo.start_fusion_start_disparity_sigma_px};
  auto est = estimateStartNoiseAtSetupPose(*init, ds->sspme, ReinitializationOptions{}, door);
  ASSERT_TRUE(est.ok()) << est.message();
  std::printf("[ measure ] door at the set-up pose: re-init - set-up %.3f px RMS per view axis, disparity %.3f px\n",
              est->offset_view_px, est->offset_disparity_px);
  EXPECT_EQ(est->mfs, init->mfCount());
  // 0.1 px: a fraction of the door's own 0.38 px (adds < 0.015 px to it in quadrature).
  EXPECT_LT(est->offset_view_px, 0.1);
  EXPECT_LT(est->offset_disparity_px, 0.1);
  EXPECT_LT(est->noise.view_sigma_px - door.view_sigma_px, 0.015);
}

}  // namespace
}  // namespace pm
