// A repeated frame (the camera delivers its predecessor's pixels again; docs/dataset.md) during
// tracking, on the station simulator's door-all at seed 12 (the whole travel, 21 frames at
// 0.5 Hz: robot, people, lighting; the repeat is frame 12, the pixels of frame 11). Tracking the
// repeat made the tracker's previous inter-frame motion the identity, the next frame shows two
// periods of conveyor travel (22 px), and LK, started from the identity prediction with 6 of 10
// MFs visible, lost the panel for the rest of the run (visible MF max 44 px). Now the repeat keeps
// the previous frame's MFs with an identity motion (event frame_repeated) and is not tracked, and
// the frame after a gap is predicted by the last motion scaled to the time since.
// The same render holds the motion prior's case (TrackingOptions::motion_prior): at frame 14 the
// occluders leave 4 MFs measured in both views, and the fine fit alone put the panel 14 mm too
// deep there (inter-frame translation error 13 mm into and 14 mm out of that frame).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/evaluation.h"
#include "engine/tracking/track_pipeline.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

TEST(RepeatedFrameSim, DoorAllKeepsThePanelAcrossARepeatedFrame) {
  if (std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "panelmark sim not available";
  // The whole travel (frames 0 = the scenario's default count).
  const std::string dir = test::renderSim("pm_repeated", "door-all", "door-all", "", 0, 12);
  ASSERT_FALSE(dir.empty()) << "render failed";
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  auto run = runTrackPipeline(*ds, *init, TrackPipelineOptions{});
  ASSERT_TRUE(run.ok()) << run.message();
  ASSERT_TRUE(run->detected_frame.has_value());

  // The repeat, after detection: the previous frame's MFs, an identity motion, the event.
  int repeated = -1;
  for (const TruthFrame& f : truth->frames)
    if (f.repeated) repeated = f.index;
  ASSERT_GT(repeated, *run->detected_frame) << "the render's repeat is no longer inside the tracked frames";
  const TrackFrameResult& r = run->frames[size_t(repeated)];
  const TrackFrameResult& p = run->frames[size_t(repeated - 1)];
  ASSERT_EQ(r.state, kStateTracking);
  bool event = false;
  for (const auto& e : r.events) event = event || e.kind == "frame_repeated";
  EXPECT_TRUE(event);
  ASSERT_EQ(r.mf_left.size(), p.mf_left.size());
  for (size_t i = 0; i < r.mf_left.size(); ++i) {
    EXPECT_EQ(r.mf_left[i], p.mf_left[i]);
    EXPECT_EQ(r.mf_right[i], p.mf_right[i]);
  }
  EXPECT_TRUE(r.motion_valid);
  EXPECT_EQ(r.motion.t, Vec3::Zero());

  // Issue 5's bar for the disturbed scenarios: visible MFs within 2.5 px, hidden within 4 px.
  auto e = evaluateTrackResult(*run, *truth);
  ASSERT_TRUE(e.ok()) << e.message();
  std::printf("[ measure ] door-all seed 12: visible max %.2f px, hidden max %.2f px, translation RMSE %.2f mm\n",
              e->both.visible.max_norm, e->both.hidden.max_norm, e->translation.rmse_norm * 1e3);
  EXPECT_LE(e->both.visible.max_norm, 2.5);
  EXPECT_LE(e->both.hidden.max_norm, 4.0);

  // Issue 5's inter-frame translation bar, 3 mm RMS; without the motion prior (measured on this
  // render: 6.5 mm) it is missed.
  TrackPipelineOptions no_prior;
  no_prior.tracking.motion_prior.enabled = false;
  auto plain = runTrackPipeline(*ds, *init, no_prior);
  ASSERT_TRUE(plain.ok()) << plain.message();
  auto ep = evaluateTrackResult(*plain, *truth);
  ASSERT_TRUE(ep.ok()) << ep.message();
  std::printf("[ measure ] door-all seed 12: translation RMSE %.2f mm with the motion prior, %.2f mm without; "
              "MF 3D RMSE Z %.2f / %.2f mm\n",
              e->translation.rmse_norm * 1e3, ep->translation.rmse_norm * 1e3, e->mf_3d.rmse[2] * 1e3,
              ep->mf_3d.rmse[2] * 1e3);
  EXPECT_LE(e->translation.rmse_norm, 0.003);
  EXPECT_LE(e->mf_3d.rmse[2], 0.010);
}

}  // namespace
}  // namespace pm
