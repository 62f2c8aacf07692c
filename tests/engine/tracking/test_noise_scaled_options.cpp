// Tracking thresholds adapted to the measured image noise (ImageNoiseOptions, tracking_options.h;
// noise_scaled_options.h) and the noise-corrected ZNCC of the reference match
// (reference_registration.h), the registration's noise-corrected gain, and the set-up's stereo
// corner options at the measured noise (stereo_corner_noise.h). Synthetic corners and noise
// images with known sigma.

#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/tracking/noise_scaled_options.h"
#include "engine/tracking/reference_registration.h"
#include "engine/tracking/stereo_corner_noise.h"
#include "engine/tracking/tracking_controller.h"
#include "tests/engine/tracking/synthetic_scene.h"

namespace pm {
namespace {

// A flange-like L corner (skin 120, wedge 150: 30 grey levels, issue 5's 25-grey kind) with its
// vertex at `c`, 8x supersampled, blurred 0.7 px (the simulator's), plus Gaussian noise `sigma`.
cv::Mat noisyCorner(const Vec2& c, double sigma, cv::RNG& rng) {
  const int s = 8;
  cv::Mat big(96 * s, 96 * s, CV_32F, cv::Scalar(120));
  for (int y = 0; y < big.rows; ++y)
    for (int x = 0; x < big.cols; ++x) {
      const double px = (x + 0.5) / s - 0.5, py = (y + 0.5) / s - 0.5;
      if (px >= c.x() && py >= c.y()) big.at<float>(y, x) = 150.0f;
    }
  cv::Mat small, noise(96, 96, CV_32F), out;
  cv::resize(big, small, cv::Size(96, 96), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(small, small, cv::Size(0, 0), 0.7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  small += noise;
  small.convertTo(out, CV_8U);
  return out;
}

struct MatchStats {
  int accepted = 0, trials = 0;
  double sq = 0.0;  // squared position error of the accepted matches
  double rms() const { return accepted ? std::sqrt(sq / accepted) : 0.0; }
};

MatchStats matchUnderNoise(double sigma, double excess_variance, bool occluded) {
  cv::RNG rng(12345);
  const Vec2 ref_c(40.0, 41.0);
  MatchStats st;
  for (int t = 0; t < 60; ++t) {
    const Vec2 cur_c(44.0 + 0.05 * t, 43.0 + 0.03 * t);  // sub-pixel positions across a pixel
    const cv::Mat ref = noisyCorner(ref_c, sigma, rng);
    cv::Mat cur = noisyCorner(cur_c, sigma, rng);
    if (occluded) {  // a flat occluder over half the window, with the sensor's noise on it
      cv::Mat patch(20, 20, CV_32F);
      rng.fill(patch, cv::RNG::NORMAL, 60.0, sigma);
      patch.convertTo(cur(cv::Rect(int(cur_c.x()) + 1, int(cur_c.y()) - 10, 20, 20)), CV_8U);
    }
    const ReferenceMatch m = registerToReference(ref, ref_c, cur, cur_c + Vec2(0.6, -0.4), Eigen::Matrix2d::Identity(),
                                                 ReferenceRegistrationOptions{}, excess_variance);
    ++st.trials;
    if (m.accepted) {
      ++st.accepted;
      st.sq += (m.position - cur_c).squaredNorm();
    }
  }
  return st;
}

// At sigma 6 a 30-grey corner's true match correlates at ~0.84 (signal variance ~190 grey^2
// against 36 of noise), below min_zncc 0.9: the plain ZNCC refuses most true matches (the
// door-all noise.sigma 6 drift). With the excess noise variance removed (6^2 - 2.5^2,
// noise.thresholds_sigma_grey) they are accepted, and land on the corner within LK's error at that noise
// (~0.6 px: issue 5's 0.2 px at sigma 2, scaled by the noise).
TEST(NoiseScaledOptions, NoiseCorrectedZnccAcceptsTrueMatchesUnderHeavyNoise) {
  const MatchStats plain = matchUnderNoise(6.0, 0.0, false);
  const MatchStats corrected = matchUnderNoise(6.0, 36.0 - 2.5 * 2.5, false);
  EXPECT_LT(plain.accepted, plain.trials / 4) << "plain ZNCC accepted " << plain.accepted;
  EXPECT_GT(corrected.accepted, corrected.trials * 9 / 10) << "corrected accepted " << corrected.accepted;
  EXPECT_LT(corrected.rms(), 0.6);
}

// The correction must not let an occluded window through: half the window covered by a flat
// occluder carries no covariance with the reference, whatever the noise.
TEST(NoiseScaledOptions, NoiseCorrectedZnccStillRejectsAnOccludedWindow) {
  const MatchStats st = matchUnderNoise(6.0, 36.0 - 2.5 * 2.5, true);
  EXPECT_LT(st.accepted, st.trials / 10) << "accepted " << st.accepted;
}

// Without excess noise the ZNCC is the plain one: the sigma-2 behaviour is kept bit for bit.
TEST(NoiseScaledOptions, NoExcessNoiseKeepsThePlainZncc) {
  cv::RNG rng(7);
  const Vec2 c(40.0, 41.0);
  const cv::Mat ref = noisyCorner(c, 2.0, rng), cur = noisyCorner(c + Vec2(2.3, 1.6), 2.0, rng);
  const ReferenceMatch a = registerToReference(ref, c, cur, c + Vec2(2.6, 1.2), Eigen::Matrix2d::Identity(), {});
  const ReferenceMatch b = registerToReference(ref, c, cur, c + Vec2(2.6, 1.2), Eigen::Matrix2d::Identity(), {}, 0.0);
  EXPECT_EQ(a.zncc, b.zncc);
  EXPECT_EQ(a.position, b.position);
  const ReferenceMatch k = registerToReference(ref, c, cur, c + Vec2(2.6, 1.2), Eigen::Matrix2d::Identity(), {}, 2.0);
  EXPECT_GT(k.zncc, a.zncc);  // removing noise variance raises the correlation of the same windows
}

// The region's noise is measured, not the image's: left half sigma 2, right half sigma 6 (a
// flat grey with a strong edge pattern the median ignores), MFs in the right half.
TEST(NoiseScaledOptions, MeasuresTheNoiseAroundTheMfs) {
  cv::RNG rng(3);
  cv::Mat f(480, 640, CV_32F, cv::Scalar(128)), n2(480, 320, CV_32F), n6(480, 320, CV_32F);
  for (int x = 0; x < 640; x += 40) f(cv::Rect(x, 0, 20, 480)) += 40.0;  // edges every 20 px
  rng.fill(n2, cv::RNG::NORMAL, 0.0, 2.0);
  rng.fill(n6, cv::RNG::NORMAL, 0.0, 6.0);
  f(cv::Rect(0, 0, 320, 480)) += n2;
  f(cv::Rect(320, 0, 320, 480)) += n6;
  cv::Mat g;
  f.convertTo(g, CV_8U);
  const std::vector<Vec2> right_mfs = {{400, 100}, {560, 120}, {480, 380}};
  const std::vector<Vec2> left_mfs = {{40, 100}, {240, 120}, {160, 380}};
  // The Immerkaer median estimate is unbiased within a few % on pure Gaussian noise.
  EXPECT_NEAR(mfRegionNoiseSigma(g, right_mfs, 24), 6.0, 0.4);
  EXPECT_NEAR(mfRegionNoiseSigma(g, left_mfs, 24), 2.0, 0.2);
  EXPECT_EQ(mfRegionNoiseSigma(cv::Mat(), right_mfs, 24), 0.0);
}

// ReferenceRegistrationOptions::gain_noise_correction. Started on the true corner, the
// registration of a noisy reference window into a noisy current one is pulled toward the wedge
// (the window's more structured side) because the noise dilutes its gain: with this corner at
// sigma 6 the mean error along the wedge's diagonal is ~0.18 px (400 noise draws, standard error
// ~0.02 px). Removing the excess variance (6^2 - 2.5^2, 83% of the noise) from the gain's normal
// equation must remove at least half of the pull (what stays: the assumed noise's share and the
// current window's gradient noise). Without excess noise nothing changes, bit for bit.
double meanPullAlongTheWedge(double sigma, double excess_variance, bool correct, double* se) {
  const Vec2 ref_c(40.3, 41.7), cur_c(47.6, 44.2);
  cv::RNG none(1);
  const cv::Mat ref0 = noisyCorner(ref_c, 0.0, none), cur0 = noisyCorner(cur_c, 0.0, none);
  cv::Mat ref_f, cur_f;
  ref0.convertTo(ref_f, CV_32F);
  cur0.convertTo(cur_f, CV_32F);
  cv::RNG rng(99);
  ReferenceRegistrationOptions o;
  o.gain_noise_correction = correct;
  const Vec2 diagonal = Vec2(1.0, 1.0).normalized();  // into the wedge (x, y >= vertex)
  double sum = 0.0, sq = 0.0;
  const int n = 400;
  cv::Mat noise(ref_f.size(), CV_32F), ref, cur;
  for (int t = 0; t < n; ++t) {
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    cv::Mat(ref_f + noise).convertTo(ref, CV_8U);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    cv::Mat(cur_f + noise).convertTo(cur, CV_8U);
    const ReferenceMatch m = registerToReference(ref, ref_c, cur, cur_c, Eigen::Matrix2d::Identity(), o, excess_variance);
    const double e = (m.position - cur_c).dot(diagonal);
    sum += e;
    sq += e * e;
  }
  const double mean = sum / n;
  if (se) *se = std::sqrt((sq / n - mean * mean) / n);
  return mean;
}

TEST(NoiseScaledOptions, GainNoiseCorrectionRemovesThePullTowardTheWedge) {
  const double excess = 36.0 - 2.5 * 2.5;
  double se = 0.0;
  const double plain = meanPullAlongTheWedge(6.0, excess, false, &se);
  const double corrected = meanPullAlongTheWedge(6.0, excess, true, nullptr);
  std::printf("[ measure ] pull along the wedge diagonal at sigma 6: plain %.3f, corrected %.3f px (SE %.3f)\n", plain,
              corrected, se);
  EXPECT_GT(plain, 5.0 * se) << "the dilution pull this test is about";
  EXPECT_LT(std::abs(corrected), 0.5 * plain);
  // No excess noise: the option changes nothing.
  cv::RNG rng(5);
  const Vec2 c(40.0, 41.0);
  const cv::Mat ref = noisyCorner(c, 2.0, rng), cur = noisyCorner(c + Vec2(2.3, 1.6), 2.0, rng);
  ReferenceRegistrationOptions off;
  off.gain_noise_correction = false;
  const ReferenceMatch a = registerToReference(ref, c, cur, c + Vec2(2.6, 1.2), Eigen::Matrix2d::Identity(), {}, 0.0);
  const ReferenceMatch b = registerToReference(ref, c, cur, c + Vec2(2.6, 1.2), Eigen::Matrix2d::Identity(), off, 0.0);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.zncc, b.zncc);
}

// StereoCornerOptions::noise_reference_sigma_grey: at the renders' sigma-2 noise the options stay
// as given (bit for bit); at sigma 6 the disagreement limit scales by the noise ratio and the
// cornerSubPix disparity weight by its inverse square. The ratio follows the measured noise
// (Immerkaer median estimate: within a few % on Gaussian noise, MeasuresTheNoiseAroundTheMfs).
TEST(NoiseScaledOptions, StereoCornerOptionsScaleOnlyAboveTheReferenceNoise) {
  cv::RNG rng(11);
  auto frame = [&](double sigma) {
    cv::Mat f(480, 640, CV_32F, cv::Scalar(128)), n(480, 640, CV_32F);
    for (int x = 0; x < 640; x += 40) f(cv::Rect(x, 0, 20, 480)) += 40.0;
    rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
    cv::Mat g;
    cv::Mat(f + n).convertTo(g, CV_8U);
    return g;
  };
  const std::vector<Vec2> mfs = {{200, 150}, {440, 160}, {320, 330}};
  const StereoCornerOptions o;
  const cv::Mat l2 = frame(2.0), r2 = frame(2.0);
  const StereoCornerNoise quiet = stereoCornerOptionsAtNoise(o, l2, r2, mfs, mfs);
  EXPECT_EQ(quiet.ratio, 1.0);
  EXPECT_EQ(quiet.options.max_disagreement_px, o.max_disagreement_px);
  EXPECT_EQ(quiet.options.corner_disparity_weight, o.corner_disparity_weight);
  const cv::Mat l6 = frame(6.0), r6 = frame(6.0);
  const StereoCornerNoise loud = stereoCornerOptionsAtNoise(o, l6, r6, mfs, mfs);
  EXPECT_NEAR(loud.measured_sigma_grey, 6.0, 0.4);
  EXPECT_DOUBLE_EQ(loud.ratio, loud.measured_sigma_grey / o.noise_reference_sigma_grey);
  EXPECT_DOUBLE_EQ(loud.options.max_disagreement_px, o.max_disagreement_px * loud.ratio);
  EXPECT_DOUBLE_EQ(loud.options.corner_disparity_weight, o.corner_disparity_weight / (loud.ratio * loud.ratio));
  StereoCornerOptions never = o;
  never.noise_reference_sigma_grey = 0.0;
  EXPECT_EQ(stereoCornerOptionsAtNoise(never, l6, r6, mfs, mfs).ratio, 1.0);
}

// Scaling: only above the assumed noise; the image-space tolerances by the noise ratio.
TEST(NoiseScaledOptions, ScalesOnlyAboveTheAssumedNoise) {
  const TrackingOptions o;
  const NoiseScaling quiet = noiseScaling(2.2, o);  // the sigma-2 renders read 1.96-2.19
  EXPECT_EQ(quiet.ratio, 1.0);
  EXPECT_EQ(quiet.excess_variance_grey2, 0.0);
  const TrackingOptions same = scaleTrackingOptionsToNoise(o, quiet);
  EXPECT_EQ(same.fine.image_drift_px, o.fine.image_drift_px);
  EXPECT_EQ(same.motion_prior.image_sigma_px, o.motion_prior.image_sigma_px);
  const NoiseScaling loud = noiseScaling(6.0, o);
  EXPECT_DOUBLE_EQ(loud.ratio, 6.0 / o.noise.thresholds_sigma_grey);
  EXPECT_DOUBLE_EQ(loud.excess_variance_grey2, 36.0 - o.noise.thresholds_sigma_grey * o.noise.thresholds_sigma_grey);
  const TrackingOptions s = scaleTrackingOptionsToNoise(o, loud);
  EXPECT_DOUBLE_EQ(s.fine.image_drift_px, o.fine.image_drift_px * loud.ratio);
  EXPECT_DOUBLE_EQ(s.motion_prior.image_sigma_px, o.motion_prior.image_sigma_px * loud.ratio);
  EXPECT_EQ(s.lk.residual_gate, o.lk.residual_gate);  // not scaled (tracking_options.h)
  EXPECT_EQ(noiseScaling(std::nan(""), o).ratio, 1.0);
}

// The controller measures its start frames (the synthetic scene: sigma 2 noise on a textured
// panel) and reports it; at sigma 2 nothing is scaled.
TEST(NoiseScaledOptions, ControllerReportsTheStartNoise) {
  test::SyntheticScene scene(1);
  const test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  auto ctl = TrackingController::create(scene.rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right}, TrackingOptions{});
  ASSERT_TRUE(ctl.ok()) << ctl.message();
  EXPECT_GT(ctl->noise().measured_sigma_grey, 1.0);
  EXPECT_LT(ctl->noise().measured_sigma_grey, 2.5);
  EXPECT_EQ(ctl->noise().ratio, 1.0);
  EXPECT_EQ(ctl->options().fine.image_drift_px, TrackingOptions{}.fine.image_drift_px);
  int events = 0;
  for (const SupervisionEvent& e : ctl->last().events) events += e.kind == "image_noise";
  EXPECT_EQ(events, 1);
  TrackingOptions off;
  off.noise.measure = false;
  auto plain = TrackingController::create(scene.rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right}, off);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->noise().measured_sigma_grey, 0.0);
}

}  // namespace
}  // namespace pm
