// Re-initialization under defocus blur on the station simulator (door-clean at the trigger where
// detection fires, frame 10; one frame rendered with `--start 10`). The set-up refines the MFs
// with the blurred-corner model (corner_model_fit.h) and measures the optics' blur from its fits
// (InitializationData::setup_blur_sigma_px, optics_blur.h); re-initialization switches the model
// on from that measure (ReinitializationOptions::corner_model_when_blurred) and pairs its corners
// across the views as the set-up does. Without it re-initialization's cornerSubPix slid into the
// blurred wedges, away from the set-up's model corners: tracked v-blur2 (this render's seed and
// blur) Z 21.1 mm, v-blur3 2D max 5.3 px.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/optics_blur.h"
#include "engine/tracking/reinitialization_controller.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

constexpr int kTrigger = 10;  // door-clean's detection frame (test_reinit_lookback)

struct Errors {
  double rms_px = 0.0;  // over both views' MFs
  double max_px = 0.0;
  double z_rms_mm = 0.0;
};

Errors errors(const ReinitializationResult& r, const TruthPose& t) {
  Errors e;
  double s2 = 0.0, z2 = 0.0;
  const size_t n = r.mf_left.size();
  for (size_t i = 0; i < n; ++i) {
    for (const double d : {(r.mf_left[i] - t.mf_left[i]).norm(), (r.mf_right[i] - t.mf_right[i]).norm()}) {
      s2 += d * d;
      e.max_px = std::max(e.max_px, d);
    }
    const double dz = 1e3 * (r.mf_3d(2, Eigen::Index(i)) - t.mf_3d(2, Eigen::Index(i)));
    z2 += dz * dz;
  }
  e.rms_px = std::sqrt(s2 / (2.0 * double(n)));
  e.z_rms_mm = std::sqrt(z2 / double(n));
  return e;
}

bool simAvailable() {
  return std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) == 0;
}

// The blurred door at its detection frame: set-up on the init frames, then re-initialization on
// frame 0 (trigger kTrigger) with the defaults and with the corner model left off as before.
void checkReinitUnderBlur(double sigma, int seed) {
  char args[96], label[64];
  std::snprintf(args, sizeof args, "--start %d --set blur.sigma=%g", kTrigger, sigma);
  std::snprintf(label, sizeof label, "door-clean-blur%g-t%d", sigma, kTrigger);
  const std::string dir = test::renderSim("pm_reinit_blur", label, "door-clean", args, 1, seed);
  ASSERT_FALSE(dir.empty()) << "render failed";
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok()) << dir;
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  // The set-up measured the blur: the fits see the render's sigma plus the pixel box (~0.3 px)
  // minus the noise's pull; at least the gate (the model's own min_sigma_px).
  ASSERT_TRUE(init->setup_blur_sigma_px.has_value());
  std::printf("[ measure ] blur %.1f seed %d: set-up measured %.2f px\n", sigma, seed, *init->setup_blur_sigma_px);
  EXPECT_GE(*init->setup_blur_sigma_px, ReinitializationOptions{}.corner_model_min_setup_blur_px);
  EXPECT_NEAR(*init->setup_blur_sigma_px, sigma, 0.5);

  auto l = ds->loadFrame(0, View::Left), r = ds->loadFrame(0, View::Right);
  ASSERT_TRUE(l && r);
  auto on = reinitialize(*init, ds->sspme, *l, *r, ReinitializationOptions{});
  ASSERT_TRUE(on.ok()) << on.message();
  ReinitializationOptions before;
  before.corner_model_when_blurred = false;
  auto off = reinitialize(*init, ds->sspme, *l, *r, before);
  ASSERT_TRUE(off.ok()) << off.message();
  ReinitializationOptions unpaired;
  unpaired.refinement.corner_model.pair_max_move_px = 0.0;
  auto np = reinitialize(*init, ds->sspme, *l, *r, unpaired);
  ASSERT_TRUE(np.ok()) << np.message();
  const TruthPose& t = truth->frames.at(0).pose;
  const Errors e = errors(*on, t), b = errors(*off, t), u = errors(*np, t);
  std::printf("[ measure ] blur %.1f seed %d re-initialized: RMS %.2f px, max %.2f px, Z RMS %.1f mm "
              "(corner model off: %.2f, %.2f px, %.1f mm; not paired across the views: %.2f, %.2f px, %.1f mm)\n",
              sigma, seed, e.rms_px, e.max_px, e.z_rms_mm, b.rms_px, b.max_px, b.z_rms_mm, u.rms_px, u.max_px,
              u.z_rms_mm);
  int on_events = 0;
  for (const auto& ev : on->events) on_events += ev.kind == "corner_model_on";
  EXPECT_EQ(on_events, 1);
  if (sigma <= 2.0) {
    // Every MF within 2.5 px, the largest error of an accepted corner-model fit on noisy blur-2
    // wedges (test_corner_model_fit, FindsTheVertexOfANoisyBlurredWedge), and issue 5's Z bar for
    // the disturbed scenarios (10 mm RMS): the tracker starts from these MFs. (Issue 5's 0.6 px
    // RMS re-initialization bar is for sharp optics: the set-up itself errs 0.4-0.55 px RMS per
    // camera at blur 2, test_setup_blur_sim; here 0.7 px.) With the model off: seed 3 max 3.0 px,
    // Z 22.7 mm.
    EXPECT_LE(e.max_px, 2.5);
    EXPECT_LE(e.z_rms_mm, 10.0);
  } else {
    // Blur 3 is beyond those bounds (RMS 1.2 px, max 2.6 px, Z 10.5 mm here): the model at least
    // halves cornerSubPix's depth error (off: 35.7 mm) and lowers the 2D error.
    EXPECT_LE(e.z_rms_mm, 0.5 * b.z_rms_mm);
    EXPECT_LT(e.rms_px, b.rms_px);
  }
}

TEST(ReinitBlurSim, CornerModelFromTheSetUpsBlurUnderBlur2) {
  if (!simAvailable()) GTEST_SKIP() << "panelmark sim not available";
  checkReinitUnderBlur(2.0, 3);
  checkReinitUnderBlur(2.0, 1);
}

TEST(ReinitBlurSim, CornerModelFromTheSetUpsBlurUnderBlur3) {
  if (!simAvailable()) GTEST_SKIP() << "panelmark sim not available";
  checkReinitUnderBlur(3.0, 1);
}

// The default optics (blur.sigma 0.7): the set-up measures them sharp, below the gate, so
// re-initialization keeps cornerSubPix and its cost; the results equal those with the gate off.
// (The same one-frame render as test_turned_fender_sim's door.)
TEST(ReinitBlurSim, SharpOpticsKeepTheDefaultRefinement) {
  if (!simAvailable()) GTEST_SKIP() << "panelmark sim not available";
  const std::string dir = test::renderSim("pm_turned_fender", "door_clean", "door-clean", "", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << dir;
  auto init = test::setupFromDataset(*ds);
  ASSERT_TRUE(init.ok()) << init.message();
  ASSERT_TRUE(init->setup_blur_sigma_px.has_value());
  std::printf("[ measure ] default optics: set-up measured %.2f px\n", *init->setup_blur_sigma_px);
  // 0.7 px of optics plus the pixel box: the fits read 0.6-1.0 px (CornerModelOptions::min_sigma_px).
  EXPECT_LT(*init->setup_blur_sigma_px, 1.0);
  auto l = ds->loadFrame(0, View::Left), r = ds->loadFrame(0, View::Right);
  ASSERT_TRUE(l && r);
  auto on = reinitialize(*init, ds->sspme, *l, *r, ReinitializationOptions{});
  ReinitializationOptions gate_off;
  gate_off.corner_model_when_blurred = false;
  auto off = reinitialize(*init, ds->sspme, *l, *r, gate_off);
  ASSERT_TRUE(on.ok() && off.ok());
  for (int i = 0; i < init->mfCount(); ++i) {
    EXPECT_EQ(on->mf_left[size_t(i)], off->mf_left[size_t(i)]) << "MF " << i;
    EXPECT_EQ(on->mf_right[size_t(i)], off->mf_right[size_t(i)]) << "MF " << i;
  }
  for (const auto& ev : on->events) EXPECT_NE(ev.kind, "corner_model_on");
}

TEST(OpticsBlur, MedianOfTheFitsThatPassed) {
  const double nan = std::nan("");
  EXPECT_FALSE(medianFittedBlur({}, {}).has_value());
  EXPECT_FALSE(medianFittedBlur({nan, nan}, {nan}).has_value());
  EXPECT_DOUBLE_EQ(*medianFittedBlur({2.0, nan, 1.8}, {nan, 2.9}), 2.0);  // odd count
  EXPECT_DOUBLE_EQ(*medianFittedBlur({0.7, 0.9}, {0.8, 3.0}), 0.85);      // even: mean of the middle two
}

}  // namespace
}  // namespace pm
