// The tracking controller through the simulator's lighting change (issue 5, door-light): global
// dimming, a lamp sweeping the panel and a darkening disc. Started from the true MFs of frame 0
// (isolates the tracker from detection and re-initialization) and run over frames 1-8, where
// the dimming is fastest (docs/simulator.md: 35 % x 0.7 over a cosine; up to ~11 grey levels
// per frame on the skin). Rendered by `panelmark sim` (9 frames); skipped without the binary.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/geometry/error_measures.h"
#include "engine/tracking/tracking_controller.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

struct LightRun {
  bool ok = false;
  double max_2d = 0, rmse_2d = 0;
  AxisErrors<3> e3d;
  int offset_events = 0;
};

LightRun trackFromTruth(const std::string& dir, const TrackingOptions& options) {
  LightRun run;
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  EXPECT_TRUE(ds.ok() && truth.ok());
  if (!ds || !truth) return run;
  auto l0 = ds->loadFrame(0, View::Left), r0 = ds->loadFrame(0, View::Right);
  EXPECT_TRUE(l0.ok() && r0.ok());
  if (!l0 || !r0) return run;
  const TruthPose& p0 = truth->frames.at(0).pose;
  auto ctl = TrackingController::create(ds->sspme, {*l0, *r0, p0.mf_left, p0.mf_right}, options);
  EXPECT_TRUE(ctl.ok()) << (ctl.ok() ? "" : ctl.message());
  if (!ctl) return run;
  double sq = 0;
  long count = 0;
  Points3 est(3, 0), tru(3, 0);
  for (int k = 1; k < ds->frameCount(); ++k) {
    auto l = ds->loadFrame(k, View::Left), r = ds->loadFrame(k, View::Right);
    EXPECT_TRUE(l.ok() && r.ok());
    if (!l || !r) return run;
    auto f = ctl->track(*l, *r);
    EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.message());
    if (!f) return run;
    const TruthPose& t = truth->frames.at(size_t(k)).pose;
    double worst = 0;
    for (size_t i = 0; i < t.mf_left.size(); ++i)
      for (const double d : {(f->mf_left[i] - t.mf_left[i]).norm(), (f->mf_right[i] - t.mf_right[i]).norm()}) {
        worst = std::max(worst, d);
        sq += d * d;
        ++count;
      }
    run.max_2d = std::max(run.max_2d, worst);
    for (const auto& e : f->events) run.offset_events += e.kind == "lk_brightness_change";
    est.conservativeResize(3, est.cols() + f->mf_3d.cols());
    est.rightCols(f->mf_3d.cols()) = f->mf_3d;
    tru.conservativeResize(3, tru.cols() + t.mf_3d.cols());
    tru.rightCols(t.mf_3d.cols()) = t.mf_3d;
    std::printf("  frame %d: worst MF %.2f px\n", k, worst);
  }
  run.rmse_2d = count ? std::sqrt(sq / double(count)) : 0;
  run.e3d = axisErrors<3>(est, tru);
  run.ok = true;
  return run;
}

class LightingSim : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << "panelmark sim not available at " << test::panelmarkBinary();
  }
};

// Every MF is visible in door-light, so issue 5's visible-MF bound applies to all of them:
// 2D max <= 2.5 px, 3D RMSE <= 3 mm in X and Y, <= 10 mm in Z. Without the brightness-change
// check (lk.brightness_change = false, LK on raw intensities as in the thesis) LK follows the
// lighting: the same run must then break the 2D bound, or the scene does not test the fix.
TEST_F(LightingSim, BrightnessCheckKeepsTheMfsThroughTheLightingChange) {
  const std::string dir = test::renderSim("pm_light_sim", "door-light", "door-light", "", 9);
  ASSERT_FALSE(dir.empty()) << "panelmark sim failed";
  // The drift correction against the reference appearance (tracking.reference) pulls LK back
  // from the lighting drift too (without the check: max 1.47 px, Z 10.2 mm with it on); it is
  // off in both runs so that this test isolates the brightness check.
  TrackingOptions on;
  on.reference.enabled = false;
  const LightRun with = trackFromTruth(dir, on);
  TrackingOptions off = on;
  off.lk.brightness_change = false;
  const LightRun without = trackFromTruth(dir, off);
  ASSERT_TRUE(with.ok && without.ok);
  std::printf("door-light frames 1-8: with the brightness check 2D RMSE %.2f px, max %.2f px, 3D RMSE %.1f/%.1f/%.1f mm, "
              "%d brightness events; without %.2f px, max %.2f px, Z %.1f mm\n",
              with.rmse_2d, with.max_2d, 1e3 * with.e3d.rmse.x(), 1e3 * with.e3d.rmse.y(),
              1e3 * with.e3d.rmse.z(), with.offset_events, without.rmse_2d, without.max_2d,
              1e3 * without.e3d.rmse.z());
  EXPECT_LE(with.max_2d, 2.5);
  EXPECT_LE(with.e3d.rmse.x(), 3e-3);
  EXPECT_LE(with.e3d.rmse.y(), 3e-3);
  EXPECT_LE(with.e3d.rmse.z(), 10e-3);
  EXPECT_GT(with.offset_events, 0);
  EXPECT_GT(without.max_2d, 2.5) << "raw LK stays within 2.5 px: the lighting change does not test the fix";
}

}  // namespace
}  // namespace pm
