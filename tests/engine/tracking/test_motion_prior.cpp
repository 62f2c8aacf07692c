// The constant-velocity motion prior (engine/tracking/motion_prior.h) and its effect in the
// re-projection fit of the pose (pose_refinement.h PosePrior), on the station's default rig:
// the prediction of a constant motion, its uncertainty growing with the elapsed time, and the
// prior holding only the pose directions that the MFs' image observations fix poorly; the
// velocity object detection measured on the arrival (arrival_velocity.h) seeding the history
// right after re-initialization.

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "engine/geometry/pose_refinement.h"
#include "engine/station/default_rigs.h"
#include "engine/tracking/arrival_velocity.h"
#include "engine/tracking/motion_prior.h"
#include "engine/tracking/stereo_measurement.h"

namespace pm {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Ten MFs on a door-like panel at ~3.1 m (as test_pose_refinement), slightly curved.
Points3 panel() {
  Points3 p(3, 10);
  const double uv[10][2] = {{-0.30, -0.27}, {0.24, -0.27}, {0.24, -0.03}, {-0.30, -0.03}, {-0.24, -0.21},
                            {0.18, -0.21},  {0.18, -0.09}, {-0.24, -0.09}, {-0.10, 0.04}, {0.08, 0.04}};
  for (int k = 0; k < 10; ++k) p.col(k) = Vec3(uv[k][0], uv[k][1], 3.1 + 0.2 * uv[k][0] * uv[k][0]);
  return p;
}

// One conveyor step: 30 mm along X (1.5 cm/s at 0.5 Hz) and a slow turn (a curved path).
RigidTransform step() {
  return {Eigen::AngleAxisd(0.2 * kDeg, Vec3(0, 1, 0)).toRotationMatrix(), Vec3(0.03, 0.0, 0.002)};
}

// The information a fit of all ten MFs in both views would report (J^T J, px^2), at `pose`.
Matrix6 fullInformation(const StereoRig& rig, const Points3& ref, const RigidTransform& pose) {
  std::vector<Vec2> l, r;
  std::vector<int> all;
  for (long k = 0; k < ref.cols(); ++k) {
    const Vec3 X = pose.apply(ref.col(k));
    l.push_back(rig.left.project(rig.right_to_left.apply(X)));
    r.push_back(rig.right.project(X));
    all.push_back(int(k));
  }
  return refinePoseByReprojection(rig, ref, l, r, all, pose).information;
}

TEST(MotionPrior, PredictsAConstantMotionAndGrowsItsUncertaintyWithTheElapsedTime) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  const Vec3 anchor = ref.rowwise().mean();
  MotionPriorOptions o;
  MotionPrior prior(anchor, o);
  RigidTransform pose;
  EXPECT_FALSE(prior.predict(2.0)) << "no poses yet";
  prior.record(std::nan(""), pose, fullInformation(rig, ref, pose), nullptr);
  EXPECT_FALSE(prior.predict(2.0)) << "one pose gives no velocity";
  for (int k = 1; k <= 4; ++k) {
    pose = step() * pose;
    prior.record(2.0, pose, fullInformation(rig, ref, pose), nullptr);
  }
  EXPECT_EQ(prior.size(), size_t(o.velocity_frames) + 1);
  // The next frame (2 s) and the one after a dropped frame (4 s): one and two steps ahead.
  auto p1 = prior.predict(2.0), p2 = prior.predict(4.0);
  ASSERT_TRUE(p1 && p2);
  const RigidTransform t1 = step() * pose, t2 = step() * step() * pose;
  // The scaled screw's translation is first order: (R - I) t of the 0.6 deg over the velocity
  // baseline, ~0.1 mm at the panel (against a prior sigma of mm).
  EXPECT_LT(priorError(t1, *p1).tail<3>().norm(), 2e-4);
  EXPECT_LT(priorError(t2, *p2).tail<3>().norm(), 2e-4);
  EXPECT_LT(priorError(t1, *p1).head<3>().norm(), 1e-8);  // radians: the rotation is exact
  // Twice the time: less information in every direction (the process noise grows linearly, the
  // extrapolated poses' noise by (1 + s), s = elapsed / the 6 s baseline: 1.33 -> 1.67).
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix6> es(p2->information, p1->information);
  EXPECT_LE(es.eigenvalues().maxCoeff(), 1.0 / (1.67 * 1.67 / (1.33 * 1.33)) + 1e-3);
  // Along the path (X) the process noise is along_sigma, across it (Y) across_sigma, per second.
  const Matrix6 cov = o.image_sigma_px * o.image_sigma_px * p1->information.inverse();
  EXPECT_NEAR(std::sqrt(cov(3, 3)), o.along_sigma_mm_per_s * 2.0e-3, 0.5e-3);
  EXPECT_GT(std::sqrt(cov(4, 4)), o.across_sigma_mm_per_s * 2.0e-3);
  EXPECT_LT(std::sqrt(cov(4, 4)), 0.5 * std::sqrt(cov(3, 3)));
  // A frame without a fit: nothing to extrapolate from; an unknown elapsed time: no prior.
  EXPECT_FALSE(prior.predict(std::nan("")));
  prior.reset();
  EXPECT_FALSE(prior.predict(2.0));
  MotionPriorOptions off;
  off.enabled = false;
  MotionPrior disabled(anchor, off);
  disabled.record(std::nan(""), pose, fullInformation(rig, ref, pose), nullptr);
  disabled.record(2.0, step() * pose, fullInformation(rig, ref, step() * pose), nullptr);
  EXPECT_FALSE(disabled.predict(2.0));
}

struct Fit {
  RigidTransform pose;
  Matrix6 information;
};

// The re-projection fit of the truth's MFs with 0.2 px noise (LK's per-frame error, issue 5),
// started 5 mm and 0.5 deg off the truth.
Fit fitWith(const StereoRig& rig, const Points3& ref, const RigidTransform& truth, const PoseObservations& used,
            const Vec2& bias_left8, std::mt19937& rng, const PosePrior* prior) {
  std::normal_distribution<double> px(0.0, 0.2);
  std::vector<Vec2> l, r;
  for (long k = 0; k < ref.cols(); ++k) {
    const Vec3 X = truth.apply(ref.col(k));
    l.push_back(rig.left.project(rig.right_to_left.apply(X)) + Vec2(px(rng), px(rng)));
    r.push_back(rig.right.project(X) + Vec2(px(rng), px(rng)));
  }
  l[8] += bias_left8;
  const RigidTransform start{Eigen::AngleAxisd(0.5 * kDeg, Vec3(1, 0, 0)).toRotationMatrix() * truth.R,
                             truth.t + Vec3(0.0, 0.0, 0.005)};
  const PoseRefinement f = refinePoseByReprojection(rig, ref, l, r, used, start, {}, prior);
  return {f.reference_to_current, f.information};
}

// A prior as the tracker's at 0.5 Hz: 20 mm along the path (X), 3 mm across (Y, Z; the across
// process noise plus the extrapolated poses' own ~2 mm), 0.6 deg, its prediction `off` the truth.
PosePrior priorAt(const RigidTransform& truth, const Vec3& anchor, const Vec3& off) {
  PosePrior p;
  p.anchor = anchor;
  p.predicted = {truth.R, truth.t + off};
  Eigen::Matrix<double, 6, 1> sd;
  sd << 0.6 * kDeg, 0.6 * kDeg, 0.6 * kDeg, 0.020, 0.003, 0.003;
  const double image_sigma_px = MotionPriorOptions{}.image_sigma_px;
  p.information = (image_sigma_px * image_sigma_px * sd.cwiseInverse().array().square()).matrix().asDiagonal();
  return p;
}

TEST(MotionPrior, HoldsOnlyThePoseDirectionsTheMfsDoNotFix) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  const Vec3 anchor = ref.rowwise().mean();
  const RigidTransform truth{Eigen::AngleAxisd(0.03, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix(),
                             Vec3(0.03, 0.004, -0.01)};
  const Vec3 truth_anchor = truth.apply(anchor);

  // An occluder leaves 3 MFs in both views (0, 1, 8: spread, not collinear) and 2 in CamL only,
  // and its edge pulls MF 8 by 0.8 px in CamL (the disparity of one MF: ~15 mm of its depth).
  PoseObservations few;
  few.left = {0, 1, 2, 3, 8};
  few.right = {0, 1, 8};
  // Every MF in both views, no bias; the prediction 10 mm off along the path (a speed ramp).
  PoseObservations all;
  for (int k = 0; k < 10; ++k) all.left.push_back(k), all.right.push_back(k);

  std::mt19937 rng(5);
  double few_sq = 0, few_prior_sq = 0, all_change_px = 0, all_change_x = 0, few_share = 1, all_share = 0;
  const int trials = 20;
  for (int t = 0; t < trials; ++t) {
    const PosePrior exact = priorAt(truth, anchor, Vec3::Zero());
    std::mt19937 same = rng;  // the same noise with and without the prior
    const Fit a = fitWith(rig, ref, truth, few, Vec2(0.8, 0.0), rng, nullptr);
    const Fit b = fitWith(rig, ref, truth, few, Vec2(0.8, 0.0), same, &exact);
    few_sq += (a.pose.apply(anchor) - truth_anchor).squaredNorm();
    few_prior_sq += (b.pose.apply(anchor) - truth_anchor).squaredNorm();
    few_share = std::min(few_share, MotionPrior::share(exact, b.pose, b.information).max);

    // The prediction: the fit without the prior, 10 mm off along X; what it changes is due to
    // that offset alone.
    same = rng;
    const Fit c = fitWith(rig, ref, truth, all, Vec2::Zero(), rng, nullptr);
    const PosePrior ramp = priorAt(c.pose, anchor, Vec3(0.010, 0.0, 0.0));
    const Fit d = fitWith(rig, ref, truth, all, Vec2::Zero(), same, &ramp);
    // What the images fix: where the MFs project, and the panel's position along the path.
    for (long k = 0; k < ref.cols(); ++k) {
      const Vec3 p = c.pose.apply(ref.col(k)), q = d.pose.apply(ref.col(k));
      all_change_px = std::max({all_change_px, (rig.right.project(p) - rig.right.project(q)).norm(),
                                (rig.left.project(rig.right_to_left.apply(p)) - rig.left.project(rig.right_to_left.apply(q))).norm()});
    }
    all_change_x = std::max(all_change_x, std::abs(d.pose.apply(anchor).x() - c.pose.apply(anchor).x()));
    all_share = std::max(all_share, MotionPrior::share(ramp, d.pose, d.information).max);

  }
  const double few_rms = std::sqrt(few_sq / trials), few_prior_rms = std::sqrt(few_prior_sq / trials);
  std::printf("[ measure ] 3 MFs in both views + 2 in CamL, 0.8 px bias: panel centre error %.2f mm RMS, "
              "with the prior %.2f mm (its share >= %.2f); all MFs, prediction 10 mm off along X: the MFs "
              "move <= %.3f px in the images, the panel <= %.3f mm along X (largest share %.2f)\n",
              few_rms * 1e3, few_prior_rms * 1e3, few_share, all_change_px, all_change_x * 1e3, all_share);
  // Poorly fixed: issue 5's inter-frame bar is 3 mm; the fit alone misses it, the prior holds it.
  EXPECT_GT(few_rms, 0.003) << "the scene no longer leaves the pose poorly fixed";
  EXPECT_LT(few_prior_rms, 0.5 * few_rms);
  EXPECT_LT(few_prior_rms, 0.003);
  EXPECT_GT(few_share, 0.5) << "the prior should outweigh the MFs in some direction";
  // Well fixed: a prediction 10 mm off along the path (where the images fix the panel to ~0.1
  // mm) moves the MFs in the images by under a quarter of LK's 0.2 px per-frame error and the
  // panel by under 0.1 mm. (The tilt of this 0.3 m tall panel is fixed by depth differences
  // only, to ~0.8 deg even with every MF: in that direction the prior has the larger share.)
  EXPECT_LT(all_change_px, 0.05);
  EXPECT_LT(all_change_x, 0.0001);
}


// The MFs' mean image position per view (what the arrival rule's offset a + b t tracks).
Vec2 meanImage(const StereoRig& rig, const Points3& cloud, int view) {
  Vec2 m = Vec2::Zero();
  for (long k = 0; k < cloud.cols(); ++k)
    m += view == 0 ? projectLeft(rig, cloud.col(k)) : projectRight(rig, cloud.col(k));
  return m / double(cloud.cols());
}

Points3 moved(const RigidTransform& pose, const Points3& ref) {
  Points3 out(3, ref.cols());
  for (long k = 0; k < ref.cols(); ++k) out.col(k) = pose.apply(ref.col(k));
  return out;
}

// The conveyor of door-all: 1.5 cm/s along X, 8 deg down the line (Z), no rotation.
const Vec3 kVelocity(0.0149, 0.0, 0.0022);

// The door-all arrival: turned 12 deg about its own centre, 10 cm closer, 5 cm upstream.
RigidTransform turnedArrival(const Points3& ref) {
  const Vec3 c = ref.rowwise().mean();
  const Mat3 R = Eigen::AngleAxisd(12 * kDeg, Vec3(0, 1, 0)).toRotationMatrix();
  return {R, c - R * c + Vec3(-0.05, 0.0, -0.1)};
}

// The arrival trajectory's fit of a panel translating at `velocity`, measured over `span` seconds
// up to the pose `at`: the MF pattern's mean image velocity per view (finite differences over the
// span, exact for a translation up to the projection's curvature), with standard errors `se`.
ClosestApproach arrivalOf(const StereoRig& rig, const Points3& ref, const RigidTransform& at, const Vec3& velocity,
                          double span, const double se[2], std::mt19937* noise) {
  ClosestApproach a;
  a.valid = true;
  a.span_s = span;
  const RigidTransform before{at.R, at.t - velocity * span};
  for (int v = 0; v < 2; ++v) {
    a.velocity_px_s[v] = (meanImage(rig, moved(at, ref), v) - meanImage(rig, moved(before, ref), v)) / span;
    a.velocity_se_px_s[v] = se[v];
    if (noise) {
      std::normal_distribution<double> n(0.0, se[v]);
      a.velocity_px_s[v] += Vec2(n(*noise), n(*noise));
    }
  }
  return a;
}

// The door-all figures of the arrival fit (0.5 Hz, 3 frames over 4-6 s): standard errors of the
// mean image velocity 0.04-0.07 px/s in CamL, 0.09-0.15 in CamR (its MFs matched less often).
const double kArrivalSe[2] = {0.065, 0.13};

TEST(ArrivalVelocity, IsTheTranslationBothViewsImageVelocitiesShow) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  const RigidTransform at = turnedArrival(ref);
  const ClosestApproach exact = arrivalOf(rig, ref, at, kVelocity, 4.0, kArrivalSe, nullptr);
  const ArrivalVelocity v = arrivalVelocity(rig, moved(at, ref), exact);
  ASSERT_TRUE(v.valid);
  EXPECT_DOUBLE_EQ(v.span_s, 4.0);
  // Exact image velocities: the mean of the MFs' Jacobians at the end of the span against finite
  // differences over it, which the projection's curvature separates by ~1e-3 of the velocity.
  std::printf("[ measure ] velocity %.4f %.4f %.4f mm/s (truth %.4f %.4f %.4f), sigma %.3f %.3f %.3f mm/s\n",
              v.velocity.x() * 1e3, v.velocity.y() * 1e3, v.velocity.z() * 1e3, kVelocity.x() * 1e3,
              kVelocity.y() * 1e3, kVelocity.z() * 1e3, std::sqrt(v.covariance(0, 0)) * 1e3,
              std::sqrt(v.covariance(1, 1)) * 1e3, std::sqrt(v.covariance(2, 2)) * 1e3);
  EXPECT_LT((v.velocity - kVelocity).norm(), 2e-3 * kVelocity.norm()) << v.velocity.transpose();
  // Laterally both views fix it; in depth only their difference: at 3.1 m with a 0.445 m
  // baseline depth is ~Z / B = 7x less precise than X (1 px is ~2.7 mm across, ~19 mm deep).
  const double sx = std::sqrt(v.covariance(0, 0)), sy = std::sqrt(v.covariance(1, 1)), sz = std::sqrt(v.covariance(2, 2));
  EXPECT_GT(sz, 5.0 * sx);
  EXPECT_GT(sz, 5.0 * sy);
  // The covariance is what the standard errors give: over 200 noisy fits the errors' spread
  // matches it to the sampling error of 200 draws (~10 %; bounds 25 %).
  std::mt19937 rng(3);
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    const ArrivalVelocity w = arrivalVelocity(rig, moved(at, ref), arrivalOf(rig, ref, at, kVelocity, 4.0, kArrivalSe, &rng));
    ASSERT_TRUE(w.valid);
    sq += (w.velocity - v.velocity).cwiseAbs2();
  }
  const Vec3 spread = (sq / n).cwiseSqrt();
  EXPECT_NEAR(spread.x() / sx, 1.0, 0.25);
  EXPECT_NEAR(spread.y() / sy, 1.0, 0.25);
  EXPECT_NEAR(spread.z() / sz, 1.0, 0.25);
  // No fit, no span, no error estimate: nothing to seed with.
  ClosestApproach bad = exact;
  bad.valid = false;
  EXPECT_FALSE(arrivalVelocity(rig, moved(at, ref), bad).valid);
  bad = exact;
  bad.span_s = 0.0;
  EXPECT_FALSE(arrivalVelocity(rig, moved(at, ref), bad).valid);
  bad = exact;
  bad.velocity_se_px_s[1] = 0.0;
  EXPECT_FALSE(arrivalVelocity(rig, moved(at, ref), bad).valid);
  EXPECT_FALSE(arrivalVelocity(rig, Points3(3, 0), exact).valid);
}

TEST(MotionPrior, ASeededVelocityPredictsTheFirstFrameAfterTheStart) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  const Vec3 anchor = ref.rowwise().mean();
  MotionPriorOptions o;
  MotionPrior prior(anchor, o);
  const RigidTransform pose{Eigen::AngleAxisd(0.03, Vec3(0, 1, 0)).toRotationMatrix(), Vec3(0.01, 0.0, 0.0)};
  const Mat3 cov = Vec3(0.3e-3, 0.2e-3, 2.5e-3).cwiseAbs2().asDiagonal();
  EXPECT_FALSE(prior.seedVelocity(kVelocity, cov, 4.0)) << "no start pose yet";
  prior.record(std::nan(""), pose, fullInformation(rig, ref, pose), nullptr);
  EXPECT_FALSE(prior.predict(2.0)) << "one pose gives no velocity";
  EXPECT_FALSE(prior.seedVelocity(kVelocity, cov, 0.0));
  EXPECT_FALSE(prior.seedVelocity(Vec3::Constant(std::nan("")), cov, 4.0));
  ASSERT_TRUE(prior.seedVelocity(kVelocity, cov, 4.0));
  EXPECT_EQ(prior.size(), 2u);
  EXPECT_FALSE(prior.seedVelocity(kVelocity, cov, 4.0)) << "seeded once";
  // The next frame: the start pose moved on by the velocity, rotation unchanged.
  auto p = prior.predict(2.0);
  ASSERT_TRUE(p);
  const RigidTransform next{pose.R, pose.t + 2.0 * kVelocity};
  EXPECT_LT(priorError(next, *p).norm(), 1e-9);
  // Its covariance (anchor coordinates): across the path (Y) the start pose's (x (1 + s)^2, s =
  // 2 / 4) plus the velocity's 2 s x 0.2 mm/s and the process noise; in depth the velocity's 2 s
  // x 2.5 mm/s dominates; the rotation the sharpest curve's turn at the measured speed.
  const Matrix6 c = o.image_sigma_px * o.image_sigma_px * p->information.inverse();
  EXPECT_GT(std::sqrt(c(5, 5)), 2.0 * 2.5e-3);
  EXPECT_LT(std::sqrt(c(5, 5)), 2.0 * 2.5e-3 + 3e-3);
  const double turn = o.arrival_max_curvature_deg_per_cm * kDeg * kVelocity.norm() * 100.0 * 2.0;
  EXPECT_GT(std::sqrt(c(1, 1)), turn);
  EXPECT_LT(std::sqrt(c(1, 1)), turn + 0.5 * kDeg);
  // Off: the history keeps its one pose.
  MotionPriorOptions off;
  off.seed_from_arrival = false;
  MotionPrior unseeded(anchor, off);
  unseeded.record(std::nan(""), pose, fullInformation(rig, ref, pose), nullptr);
  EXPECT_FALSE(unseeded.seedVelocity(kVelocity, cov, 4.0));
  EXPECT_FALSE(unseeded.predict(2.0));
}

// Inter-frame translation errors of a track that re-initializes on all MFs, then has an occluder
// leave the MFs of one side only, 4 in both views and 1 in CamL, for three frames (door-all seeds
// 3 and 6 after their re-initialization: 3-5 MFs, those of the door's other side hidden), then
// sees every MF again. Each MF's position is off by a fixed amount common to both views plus a
// per-view noise of each frame, at the figures of door-all seeds 3 and 6's frames with every MF
// measured (the fit's residuals: 0.30 px RMS in x, 0.08 in y, 0.19 in disparity, the same MF by
// about as much in every frame): 0.3 / 0.08 px fixed, 0.14 px per view and frame. Returns the
// RMS over frames 1-6 of `trials` runs (the error at the true previous centroid, as `panelmark
// eval` scores it).
double interFrameRmse(bool seed, int trials) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  const Vec3 anchor = ref.rowwise().mean();
  MotionPriorOptions o;
  o.seed_from_arrival = seed;
  PoseObservations all, few;
  for (int k = 0; k < 10; ++k) all.left.push_back(k), all.right.push_back(k);
  few.left = {2, 5, 6, 8, 9};
  few.right = {2, 6, 8, 9};
  std::mt19937 rng(11);
  std::normal_distribution<double> lk(0.0, 0.14), bias_x(0.0, 0.3), bias_y(0.0, 0.08);
  double sq = 0.0;
  int count = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<Vec2> mf_bias(10);
    for (Vec2& b : mf_bias) b = Vec2(bias_x(rng), bias_y(rng));
    const RigidTransform start = turnedArrival(ref);
    auto truthAt = [&](int k) { return RigidTransform{start.R, start.t + kVelocity * (2.0 * k)}; };
    auto fit = [&](const RigidTransform& truth, const PoseObservations& used, const PosePrior* prior) {
      std::vector<Vec2> l, r;
      for (long k = 0; k < ref.cols(); ++k) {
        const Vec3 X = truth.apply(ref.col(k));
        l.push_back(projectLeft(rig, X) + mf_bias[size_t(k)] + Vec2(lk(rng), lk(rng)));
        r.push_back(projectRight(rig, X) + mf_bias[size_t(k)] + Vec2(lk(rng), lk(rng)));
      }
      const RigidTransform from = prior ? prior->predicted : truth;
      return refinePoseByReprojection(rig, ref, l, r, used, from, {}, prior);
    };
    MotionPrior prior(anchor, o);
    PoseRefinement last = fit(truthAt(0), all, nullptr);
    prior.record(std::nan(""), last.reference_to_current, last.information, nullptr);
    const ClosestApproach arrival = arrivalOf(rig, ref, truthAt(0), kVelocity, 4.0, kArrivalSe, &rng);
    const ArrivalVelocity v = arrivalVelocity(rig, moved(last.reference_to_current, ref), arrival);
    EXPECT_TRUE(v.valid);
    prior.seedVelocity(v.velocity, v.covariance, v.span_s);
    for (int k = 1; k <= 6; ++k) {
      const std::optional<PosePrior> p = prior.predict(2.0);
      const PoseRefinement cur = fit(truthAt(k), k <= 3 ? few : all, p ? &*p : nullptr);
      prior.record(2.0, cur.reference_to_current, cur.information, p ? &*p : nullptr);
      const Vec3 c = truthAt(k - 1).apply(anchor);
      const RigidTransform est = cur.reference_to_current * last.reference_to_current.inverse();
      const RigidTransform tru = truthAt(k) * truthAt(k - 1).inverse();
      sq += (est.apply(c) - tru.apply(c)).squaredNorm();
      ++count;
      last = cur;
    }
  }
  return std::sqrt(sq / count);
}

TEST(MotionPrior, TheArrivalVelocityHoldsTheFramesAfterAReinitializationUnderAnOccluder) {
  const int trials = 30;
  const double without = interFrameRmse(false, trials), with = interFrameRmse(true, trials);
  std::printf("[ measure ] re-initialization, 3 frames with 4 + 1 MFs on one side, 3 with all: inter-frame "
              "translation RMSE %.2f mm without the arrival seed, %.2f mm with it\n", without * 1e3, with * 1e3);
  // Issue 5's bar is 3 mm. Without the seed the first frame has no prior and the next ones a
  // velocity from the poorly fixed frames; the jump when every MF returns is the other large one.
  EXPECT_GT(without, 0.003) << "the scene no longer shows the failure";
  EXPECT_LT(with, 0.003);
  EXPECT_LT(with, 0.7 * without);
}

}  // namespace
}  // namespace pm
