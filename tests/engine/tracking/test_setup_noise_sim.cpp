// Panel-type set-up under heavy sensor noise on the station simulator (door-clean,
// noise.sigma = 6, seeds 21 and 24; one frame rendered: set-up needs only the init and background
// frames). The stereo corner step's registration disagreed with cornerSubPix's per-view
// disparity by 1.6-2.9 px on several MFs, beyond max_disagreement_px (1 px, set for the sigma-2
// renders), so those MFs kept the per-view corners, whose disparity erred by up to 2.3 px, and
// the others took half of cornerSubPix's disparity: seed 21 set-up Z RMS 20.5 mm (MF 0 43 mm),
// seed 24 16.7 mm (max 29.6). With the options scaled to the measured noise
// (StereoCornerOptions::noise_reference_sigma_grey, stereo_corner_noise.h): 4.3 / 8.2 and
// 5.7 / 12.3 mm.

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

// Bound: issue 5's Z bar of the disturbed scenarios, 10 mm RMS; the set-up model's depth error
// passes into every tracked frame (the fine fit re-projects the model), so the model alone must
// stay within it. Every MF within 2.5 x that (25 mm, ~1.3 px of disparity: the registration errs
// by <= 0.33 px at this noise, cornerSubPix's per-view disparity by up to 2.3 px).
void checkSetupDepthUnderNoise(int seed) {
  const std::string dir = test::renderSim("pm_setup_noise", "door-clean-noise6", "door-clean", "--set noise.sigma=6", 1, seed);
  ASSERT_FALSE(dir.empty()) << "render failed";
  auto ds = openDataset(dir);
  auto t = openTruth(dir);
  ASSERT_TRUE(ds.ok() && t.ok()) << "dataset or truth unreadable: " << dir;
  auto rep = test::setupReportFromDataset(*ds);
  ASSERT_TRUE(rep.ok()) << rep.message();
  const InitializationData& d = rep->data;
  ASSERT_EQ(static_cast<size_t>(d.mf_3d.cols()), t->init.mf_left.size());
  bool scaled = false;
  for (const SupervisionEvent& e : rep->events)
    if (e.kind == "stereo_corner_noise") scaled = true;
  EXPECT_TRUE(scaled) << "seed " << seed << ": no stereo_corner_noise event at sigma 6";
  double s2 = 0;
  for (Eigen::Index i = 0; i < d.mf_3d.cols(); ++i) {
    const double ez = 1e3 * std::abs(d.mf_3d(2, i) - t->init.mf_3d(2, i));
    std::printf("[ measure ] noise 6 seed %d MF %ld set-up Z error %.1f mm\n", seed, static_cast<long>(i), ez);
    EXPECT_LE(ez, 25.0) << "seed " << seed << " MF " << i;
    s2 += ez * ez;
  }
  const double rms = std::sqrt(s2 / static_cast<double>(d.mf_3d.cols()));
  std::printf("[ measure ] noise 6 seed %d set-up Z RMS %.1f mm\n", seed, rms);
  EXPECT_LE(rms, 10.0) << "seed " << seed;
}

TEST(SetupNoiseSim, DoorDepthWithinTheDisturbedBarAtNoise6) {
  if (std::system((test::panelmarkBinary() + " sim --list > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "panelmark sim not available";
  for (int seed : {21, 24}) checkSetupDepthUnderNoise(seed);
}

}  // namespace
}  // namespace pm
