// Object detection on the station simulator's arrivals (issue 5): "fires within one frame of the
// first frame in which every MF is within 10 px of its initialization position in both views"
// (door-clean), and, for a panel that arrives turned and closer (door-rotated: 15 deg, 20 cm) so
// that no frame meets that criterion, fires within one frame of its closest approach (the frame
// whose worst MF is nearest its init position), so that re-initialization can run; the same for
// door-all at 3 Hz. Rendered by `panelmark sim` (12 frames at 0.5 Hz: the init pose is passed at
// frame 10; 37 at 3 Hz); skipped without the binary.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/object_detector.h"
#include "engine/tracking/setup_controller.h"
#include "engine/tracking/track_pipeline.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

namespace fs = std::filesystem;

std::string panelmark() { return test::panelmarkBinary(); }

std::string render(const std::string& label, const std::string& scenario, const std::string& args, int frames) {
  return test::renderSim("pm_detect_sim", label, scenario, args, frames);
}

Expected<InitializationData> setupFrom(const Dataset& ds) { return test::setupFromDataset(ds); }

// Worst MF distance from its init position over both views, per frame (truth).
double worstDistance(const TruthFrame& f, const Truth& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < truth.init.mf_left.size(); ++i)
    worst = std::max({worst, (f.pose.mf_left[i] - truth.init.mf_left[i]).norm(),
                      (f.pose.mf_right[i] - truth.init.mf_right[i]).norm()});
  return worst;
}

struct DetectionRun {
  int detected = -1;
  DetectionReason reason = DetectionReason::None;
  int criterion = -1;  // first frame with every MF within 10 px in both views
  int closest = -1;    // frame with the smallest worst-MF distance
  int thesis_only = -1;  // first frame the signatures alone (no arrival rule) fire
};

// A render at a fixed seed (the arrival below was found at seed 3; PANELMARK_SIM_SEED is ignored).
std::string renderSeeded(const std::string& label, const std::string& scenario, const std::string& args, int frames,
                         int seed) {
  return test::renderSim("pm_detect_sim", label, scenario, args, frames, seed);
}

// rig: as the track pipeline runs it, with the dataset's stereo rig (the rigid MF consensus,
// ArrivalTrajectoryOptions::rigid_consensus); without it, the affine consensus alone.
DetectionRun detect(const std::string& scenario, const std::string& args = "", int frames = 12,
                    const std::string& label = "", const DetectionOptions& options = {}, int seed = 0,
                    bool rig = false) {
  DetectionRun run;
  const std::string dir = seed > 0 ? renderSeeded(label.empty() ? scenario : label, scenario, args, frames, seed)
                                   : render(label.empty() ? scenario : label, scenario, args, frames);
  if (dir.empty()) return run;
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  EXPECT_TRUE(ds.ok() && truth.ok());
  if (!ds || !truth) return run;
  auto init = setupFrom(*ds);
  EXPECT_TRUE(init.ok()) << init.message();
  if (!init) return run;
  auto created = ObjectDetector::create(*init, options);
  EXPECT_TRUE(created.ok()) << created.message();
  if (!created) return run;
  const ObjectDetector signatures_only = *created;
  ArrivalDetector arrival = rig ? ArrivalDetector(std::move(*created), ds->sspme) : ArrivalDetector(std::move(*created));
  double closest = 1e9;
  for (const TruthFrame& f : truth->frames) {
    if (f.index >= ds->frameCount()) break;
    const double worst = worstDistance(f, *truth);
    if (worst <= 10.0 && run.criterion < 0) run.criterion = f.index;
    if (worst < closest) closest = worst, run.closest = f.index;
    auto l = ds->loadFrame(f.index, View::Left), r = ds->loadFrame(f.index, View::Right);
    EXPECT_TRUE(l.ok() && r.ok());
    if (!l || !r) return run;
    auto sig = signatures_only.process(*l, *r);
    if (sig && sig->detected && run.thesis_only < 0) run.thesis_only = f.index;
    auto d = arrival.process(*l, *r, f.t);
    EXPECT_TRUE(d.ok()) << d.message();
    if (d && d->detected() && run.detected < 0) {
      run.detected = f.index;
      run.reason = d->reason;
    }
    std::printf("  %s frame %2d: worst MF %.1f px from init; offset L (%.0f, %.0f) R (%.0f, %.0f); closest approach %s%.2f s (frame t %.2f s)%s\n",
                scenario.c_str(), f.index, worst, d->offset[0].offset.x(), d->offset[0].offset.y(),
                d->offset[1].offset.x(), d->offset[1].offset.y(), d->approach.valid ? "" : "(none) ",
                d->approach.t, f.t, d->detected() ? "  DETECTED" : "");
  }
  std::printf("%s: detected %d, criterion %d, closest approach %d (%.1f px), signatures alone %d\n",
              scenario.c_str(), run.detected, run.criterion, run.closest, closest, run.thesis_only);
  return run;
}

class DetectionSim : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system((panelmark() + " sim --list > /dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << "panelmark sim not available at " << panelmark();
  }
};

TEST_F(DetectionSim, DoorCleanFiresWithinOneFrameOfTheCriterionFrame) {
  const DetectionRun r = detect("door-clean");
  ASSERT_GE(r.criterion, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.criterion), 1);
  EXPECT_EQ(r.reason, DetectionReason::Localized);
}

TEST_F(DetectionSim, DoorRotatedFiresWithinOneFrameOfItsClosestApproach) {
  const DetectionRun r = detect("door-rotated");
  // The turned panel never has every MF within 10 px: the criterion frame does not exist, and
  // the signatures alone (thesis rule with the 10-px per-MF thresholds) never fire.
  EXPECT_LT(r.criterion, 0);
  EXPECT_LT(r.thesis_only, 0);
  ASSERT_GE(r.closest, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.closest), 1);
  EXPECT_EQ(r.reason, DetectionReason::Arrived);
}

// Three times the sensor noise the arrival rule's ZNCC level was measured at (sigma 6 grey
// levels): the true matches fall to ~0.6-0.75, below the fixed 0.8, so the panel was never
// detected; the level scaled by the noise's expected attenuation of each MF's correlation fires
// at the criterion frame. Same renders for both runs.
TEST_F(DetectionSim, DoorCleanAtThreeTimesTheNoiseFiresWithinOneFrameOfTheCriterionFrame) {
  const DetectionRun r = detect("door-clean", "--set noise.sigma=6", 12, "door-clean-noise6");
  ASSERT_GE(r.criterion, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.criterion), 1);
  DetectionOptions fixed;
  fixed.arrival_reference_noise_grey = 0.0;  // the fixed 0.8
  const DetectionRun f = detect("door-clean", "--set noise.sigma=6", 12, "door-clean-noise6", fixed);
  EXPECT_LT(f.detected, 0) << "the fixed ZNCC level detects at this noise: the test no longer shows the scaling";
}

// The robot hides most of CamR's MFs at the criterion frame (4 of 10 in CamR's consensus). The
// next 0.5 Hz frame is ~11 px farther than the minimum, more than the localization tolerance, so
// waiting for a better-seen frame is not worth it (it had fired 2 frames late, at 12).
TEST_F(DetectionSim, DoorRobotFiresWithinOneFrameOfTheCriterionFrame) {
  const DetectionRun r = detect("door-robot", "", 21, "door-robot-full");  // the whole travel
  ASSERT_GE(r.criterion, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.criterion), 1);
}

// door-all at 0.5 Hz: a few frames in the search window, CamR's consensus broken by the
// occluders, so no closest approach may ever be predicted. The panel must not be missed: the
// detector fires at the latest when CamL's MFs show it moving away, one 0.5 Hz frame (~11 px)
// past the closest frame it saw (without that rule it never fired here).
TEST_F(DetectionSim, DoorAllAtHalfHertzFiresRatherThanMissingThePanel) {
  const DetectionRun r = detect("door-all", "", 21, "door-all-full");  // the whole travel
  ASSERT_GE(r.closest, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_GE(r.detected, r.closest - 1);
  EXPECT_LE(r.detected, r.closest + 2);
  EXPECT_EQ(r.reason, DetectionReason::Arrived);
}

// Above 0.5 Hz the panel moves a fraction of a pixel to a few pixels per frame, and a rule that
// waits for the offset to grow past a fixed hysteresis fired on a one-view median jump 7 frames
// early here (frame 27 for a closest approach at 34). door-all: turned 12 deg, 15 cm closer, two
// people and the robot; 2.2 cm/s without the ramp so that 37 frames at 3 Hz reach the approach.
TEST_F(DetectionSim, DoorAllAt3HzFiresWithinOneFrameOfItsClosestApproach) {
  const DetectionRun r = detect("door-all", "--fps 3 --set conveyor.speed_cm_s=2.2 --set conveyor.ramp_s=0", 37,
                                "door-all-3hz");
  EXPECT_LT(r.criterion, 0);  // turned: no frame has every MF within 10 px
  ASSERT_GE(r.closest, 0);
  ASSERT_LT(r.closest, 36);   // the approach lies inside the rendered frames
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.closest), 1);
  EXPECT_EQ(r.reason, DetectionReason::Arrived);
}

// door-all at 1 Hz (seed 3, the whole travel: the occluders and frame faults are placed by the
// sequence length): the turned panel's closest approach (frame 18, 10.6 px) is never
// within 10 px, and CamR's consensus has 4 of 10 MFs at frame 19 (the occluders). The next frame
// stayed within the tolerance of the predicted minimum for two frames past it (5.5 px per frame),
// so the rule waited, the panel left the window at frame 20, and it fired at 21, 25 px off. The
// next frame is now waited for only while it is at most the one after the frame nearest the minimum.
TEST_F(DetectionSim, DoorAllAtOneHertzDoesNotWaitPastTheClosestApproach) {
  const DetectionRun r = detect("door-all", "--fps 1", 41, "door-all-1hz", {}, 3);
  EXPECT_LT(r.criterion, 0);
  ASSERT_GE(r.closest, 0);
  ASSERT_LT(r.closest, 39);  // the approach lies inside the rendered frames
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.closest), 1);
}

// The fender arriving turned (door-rotated's arrival: 15 deg, 20 cm nearer, conveyor at 10 deg),
// seed 13, 11 frames: its closest approach is frame 9 (18.3 px). The turned, curved fender's MF
// pattern is no affine image of its init pattern (truth: up to 6.8 px off the best affine fit),
// so at most 4 of its 10 MFs agreed within 2 px: the frame nearest the minimum was not well seen,
// the next ones had no consensus, the closest approach was predicted a frame late (19.8 s for
// 17.5 s) and the detector fired only as the panel left the window (frame 12; re-initialized
// there, the panel was lost at 28 px RMS). The rigid motion of the set-up's 3D MFs is the
// pattern's exact model: with the rig the rule fires at the closest approach.
TEST_F(DetectionSim, TurnedFenderFiresWithinOneFrameOfItsClosestApproachWithTheRigidConsensus) {
  const std::string args = "--set panel.type=fender";
  const DetectionRun r = detect("door-rotated", args, 11, "fender-rotated-s13", {}, 13, true);
  EXPECT_LT(r.criterion, 0);
  ASSERT_GE(r.closest, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.closest), 1);
  EXPECT_EQ(r.reason, DetectionReason::Arrived);
  DetectionOptions affine;
  affine.trajectory.rigid_consensus = false;
  const DetectionRun a = detect("door-rotated", args, 11, "fender-rotated-s13", affine, 13, true);
  EXPECT_TRUE(a.detected < 0 || a.detected > a.closest + 1)
      << "the affine consensus fires in time here: the test no longer shows the rigid consensus";
}

// Runs the track pipeline on a render: its detection frame and the worst MF 2D error over the
// tracked frames, visible and hidden MFs apart (truth visibility).
struct PipelineRun {
  int detected = -1;
  int tracked = 0;
  double worst_visible = 0.0, worst_hidden = 0.0;
};
PipelineRun trackRender(const std::string& dir) {
  PipelineRun out;
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  EXPECT_TRUE(ds.ok() && truth.ok());
  if (!ds || !truth) return out;
  auto init = setupFrom(*ds);
  EXPECT_TRUE(init.ok()) << init.message();
  if (!init) return out;
  auto run = runTrackPipeline(*ds, *init, {});
  EXPECT_TRUE(run.ok()) << run.message();
  if (!run) return out;
  out.detected = run->detected_frame.value_or(-1);
  for (const TrackFrameResult& f : run->frames) {
    if (f.mf_left.empty()) continue;
    const TruthFrame& t = truth->frames[size_t(f.index)];
    for (size_t i = 0; i < f.mf_left.size(); ++i) {
      const double el = (f.mf_left[i] - t.pose.mf_left[i]).norm(), er = (f.mf_right[i] - t.pose.mf_right[i]).norm();
      (t.visible_left[i] ? out.worst_visible : out.worst_hidden) =
          std::max(t.visible_left[i] ? out.worst_visible : out.worst_hidden, el);
      (t.visible_right[i] ? out.worst_visible : out.worst_hidden) =
          std::max(t.visible_right[i] ? out.worst_visible : out.worst_hidden, er);
    }
    ++out.tracked;
  }
  std::printf("%s: detected %d, %d frames with MFs, worst MF %.2f px visible, %.2f px hidden\n", dir.c_str(),
              out.detected, out.tracked, out.worst_visible, out.worst_hidden);
  return out;
}

// The same arrival through the whole track pipeline: detected at the closest approach, then
// re-initialized and tracked with every MF within the 2.5 px of truth (no occluders here).
TEST_F(DetectionSim, TurnedFenderIsTrackedFromItsDetection) {
  const std::string dir = renderSeeded("fender-rotated-s13", "door-rotated", "--set panel.type=fender", 11, 13);
  ASSERT_FALSE(dir.empty());
  const PipelineRun r = trackRender(dir);
  EXPECT_LE(std::abs(r.detected - 9), 1);  // closest approach: frame 9 (18.3 px)
  EXPECT_GE(r.tracked, 2);
  EXPECT_LE(r.worst_visible, 2.5);
}

// The corner of the re-initialization range the thesis claims (4.2.2: theta_Y 30 deg, dz +40 cm
// of +-45), the fender with two people, seed 3, 11 frames: the yaw spreads the MFs' offsets by
// ~50 px across the pattern, so at its closest approach (frame 9) the worst MF is 35 px from its
// init position and the MFs' offsets span -35..+7 px in CamL, -25..+31 px in CamR. Within the
// former +-32 px search at most one frame had half of the MFs in both views and the panel was
// never detected; +-48 px (DetectionOptions::arrival_search_px) covers that spread plus one
// 0.5 Hz frame of travel. Then re-initialization registers the offset and the MFs are tracked
// within the bars (2.5 px visible, 4 px hidden).
TEST_F(DetectionSim, FenderTurned30DegAnd40cmNearerIsDetectedAtItsClosestApproachAndTracked) {
  const std::string args = "--set panel.yaw_deg=30 --set panel.offset_z_cm=40";
  const DetectionRun r = detect("fender-people", args, 11, "fender-yaw30-dz40", {}, 3, true);
  EXPECT_LT(r.criterion, 0);
  ASSERT_GE(r.closest, 0);
  ASSERT_GE(r.detected, 0);
  EXPECT_LE(std::abs(r.detected - r.closest), 1);
  DetectionOptions narrow;
  narrow.arrival_search_px = 32;
  const DetectionRun n = detect("fender-people", args, 11, "fender-yaw30-dz40", narrow, 3, true);
  EXPECT_TRUE(n.detected < 0 || n.detected > n.closest + 1)
      << "the +-32 px search detects in time here: the test no longer shows the wider search";
  const PipelineRun p = trackRender(renderSeeded("fender-yaw30-dz40", "fender-people", args, 11, 3));
  EXPECT_LE(std::abs(p.detected - r.closest), 1);
  EXPECT_GE(p.tracked, 1);
  EXPECT_LE(p.worst_visible, 2.5);
  EXPECT_LE(p.worst_hidden, 4.0);
}

}  // namespace
}  // namespace pm
