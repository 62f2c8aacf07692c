// The set-up's quality report under sensor noise (setup_quality.h): the synthetic scene's frames
// (sigma 2, MF corners of 15-40 grey levels) against the same frames with sigma 6 of extra noise.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/tracking/setup_quality.h"
#include "tests/engine/tracking/synthetic_scene.h"

namespace pm {
namespace {

InitializationData initFrom(const test::SceneFrame& f) {
  InitializationData d;
  d.init_left = f.left;
  d.init_right = f.right;
  d.mf_left = f.mf_left;
  d.mf_right = f.mf_right;
  return d;
}

cv::Mat addNoise(const cv::Mat& img, double sigma, cv::RNG& rng) {
  cv::Mat f, n(img.size(), CV_32F), out;
  img.convertTo(f, CV_32F);
  rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
  f += n;
  f.convertTo(out, CV_8U);
  return out;
}

int countKind(const std::vector<SupervisionEvent>& ev, const char* kind) {
  int n = 0;
  for (const SupervisionEvent& e : ev) n += e.kind == kind;
  return n;
}

// At the default noise the report is quiet: the measured noise is the render's, no warning, and
// every MF is determined within the bound (issue 5: 0.3 px of disparity is ~6 mm at 3.1 m; the
// scene's corners predict far less). With sigma 6 added (6.3 in all) the set-up warns, and the
// predicted depth errors grow with the noise: the Cramer-Rao bound is linear in sigma (3.2x),
// the gradient-noise removal makes it grow a little faster (measured 2.8-6.7x; a window whose
// structure the noise swamps has none: weak); MFs past the bound are listed.
TEST(SetupQuality, ReportsHeavyNoiseAndTheMfsItLeavesWeak) {
  test::SyntheticScene scene(1);
  const test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  const SetupQualityOptions o;
  std::vector<SupervisionEvent> quiet_ev;
  const SetupQuality quiet = assessSetupQuality(initFrom(f0), scene.rig(), o, quiet_ev);
  EXPECT_NEAR(quiet.noise_left_grey, 2.0, 0.3);
  EXPECT_NEAR(quiet.noise_right_grey, 2.0, 0.3);
  EXPECT_FALSE(quiet.noise_warning);
  // Measured: the bound predicts 1.8-3.2 mm for MFs 0-8 and 7.3 mm for MF 9 (a triangle
  // vertex, little gradient across x in its window).
  EXPECT_LE(quiet.weakCount(), 1);
  EXPECT_EQ(countKind(quiet_ev, "setup_image_noise"), 1);
  EXPECT_EQ(countKind(quiet_ev, "setup_mf_weak"), quiet.weakCount());

  cv::RNG rng(5);
  test::SceneFrame noisy = f0;
  noisy.left = addNoise(f0.left, 6.0, rng);
  noisy.right = addNoise(f0.right, 6.0, rng);
  std::vector<SupervisionEvent> loud_ev;
  const SetupQuality loud = assessSetupQuality(initFrom(noisy), scene.rig(), o, loud_ev);
  EXPECT_NEAR(loud.noise_left_grey, std::hypot(2.0, 6.0), 0.6);
  EXPECT_TRUE(loud.noise_warning);
  for (size_t i = 0; i < loud.depth_sigma_mm.size(); ++i) {
    ASSERT_TRUE(std::isfinite(quiet.depth_sigma_mm[i])) << "MF " << i;
    if (std::isfinite(loud.depth_sigma_mm[i])) {
      EXPECT_GT(loud.depth_sigma_mm[i], 2.5 * quiet.depth_sigma_mm[i]) << "MF " << i;
    }
    if (quiet.weak[i]) {
      EXPECT_TRUE(loud.weak[i]) << "MF " << i;
    }
  }
  EXPECT_GE(loud.weakCount(), quiet.weakCount() + 3);
  EXPECT_EQ(countKind(loud_ev, "setup_mf_weak"), loud.weakCount());
}

}  // namespace
}  // namespace pm
