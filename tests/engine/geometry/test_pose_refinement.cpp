// Pose of a reference cloud from its projections in both views (engine/geometry/pose_refinement.h)
// against Arun on triangulated points, on the station's default rig.

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "engine/geometry/pose_refinement.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

double angleDeg(const Mat3& a, const Mat3& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() * 180.0 / M_PI;
}

struct Views {
  std::vector<Vec2> left, right;
};

Views project(const StereoRig& rig, const Points3& X) {
  Views v;
  for (long k = 0; k < X.cols(); ++k) {
    v.left.push_back(rig.left.project(rig.right_to_left.apply(X.col(k))));
    v.right.push_back(rig.right.project(X.col(k)));
  }
  return v;
}

// Ten MFs on a 0.55 x 0.25 m door-like panel at ~3.1 m, slightly curved.
Points3 panel() {
  Points3 p(3, 10);
  const double uv[10][2] = {{-0.30, -0.27}, {0.24, -0.27}, {0.24, -0.03}, {-0.30, -0.03}, {-0.24, -0.21},
                            {0.18, -0.21},  {0.18, -0.09}, {-0.24, -0.09}, {-0.10, 0.04}, {0.08, 0.04}};
  for (int k = 0; k < 10; ++k)
    p.col(k) = Vec3(uv[k][0], uv[k][1], 3.1 + 0.2 * uv[k][0] * uv[k][0]);
  return p;
}

TEST(PoseRefinement, BeatsArunOnTriangulatedPointsAndFlagsAWrongMf) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  RigidTransform truth;
  truth.R = Eigen::AngleAxisd(0.03, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix();
  truth.t = Vec3(0.03, 0.004, -0.01);
  const Points3 cur = truth.applyAll(ref);
  std::mt19937 rng(11);
  std::normal_distribution<double> px(0.0, 0.2);  // LK's per-frame error (issue 5)
  const Views exact = project(rig, cur);
  // RMS distance, over MFs and views, between where a fitted pose projects the reference and
  // where the true pose does: what the tracker's re-projected MFs inherit.
  auto miss = [&](const RigidTransform& fit) {
    const Views v = project(rig, fit.applyAll(ref));
    double s = 0;
    for (size_t k = 0; k < v.left.size(); ++k)
      s += (v.left[k] - exact.left[k]).squaredNorm() + (v.right[k] - exact.right[k]).squaredNorm();
    return std::sqrt(s / double(2 * v.left.size()));
  };
  double arun_px = 0, refined_px = 0, refined_deg = 0;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    Views v = project(rig, cur);
    for (auto* list : {&v.left, &v.right})
      for (auto& p : *list) p += Vec2(px(rng), px(rng));
    if (t == 0) v.left[4] += Vec2(4.0, 3.0);  // one MF a corner away: must not bend the fit
    Points3 tri(3, ref.cols());
    for (long k = 0; k < ref.cols(); ++k) {
      auto X = triangulateLinear(rig, rig.left.undistort(v.left[size_t(k)]), rig.right.undistort(v.right[size_t(k)]));
      ASSERT_TRUE(X.ok());
      tri.col(k) = *X;
    }
    std::vector<int> all(size_t(ref.cols()));
    for (size_t k = 0; k < all.size(); ++k) all[k] = int(k);
    auto arun = estimateRigidArun(ref, tri);
    ASSERT_TRUE(arun.ok());
    const PoseRefinement r = refinePoseByReprojection(rig, ref, v.left, v.right, all, *arun);
    if (t == 0) {
      for (size_t k = 0; k < r.residual_px.size(); ++k) {
        if (k == 4) EXPECT_GT(r.residual_px[k], 4.0);
        else EXPECT_LT(r.residual_px[k], 1.0) << "MF " << k;
      }
      continue;
    }
    arun_px += miss(*arun) / (trials - 1);
    refined_px += miss(r.reference_to_current) / (trials - 1);
    refined_deg += angleDeg(r.reference_to_current.R, truth.R) / (trials - 1);
    EXPECT_LT(r.rms_px, 0.5);  // the model fits 0.2 px noise at its level
  }
  // Depth noise moves Arun's fit (measured 0.16 px); the image-space fit averages 40
  // measurements of 0.2 px for 6 parameters (0.2 sqrt(6/40) = 0.08 px at best; measured 0.11).
  EXPECT_LT(refined_px, 0.8 * arun_px) << arun_px << " vs " << refined_px;
  EXPECT_LT(refined_px, 0.15);
  EXPECT_LT(refined_deg, 1.0);  // the tilt stays weakly determined by 0.445 m of baseline
}

TEST(PoseRefinement, NoiseFreeConvergesFromAFarStart) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  RigidTransform truth{Eigen::AngleAxisd(0.1, Vec3::UnitY()).toRotationMatrix(), Vec3(0.05, 0.0, 0.02)};
  const Views v = project(rig, truth.applyAll(ref));
  const PoseRefinement r = refinePoseByReprojection(rig, ref, v.left, v.right, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9},
                                                    RigidTransform{});
  EXPECT_LT(angleDeg(r.reference_to_current.R, truth.R), 1e-6);
  EXPECT_LT((r.reference_to_current.t - truth.t).norm(), 1e-7);
  EXPECT_LT(r.rms_px, 1e-6);
}

// Per-view observations: 2 MFs seen in both views, 3 in CamL only, 3 in CamR only; the other
// view's positions are garbage (20 px off) and must not matter. Noise-free the pose is exact;
// the residuals are reported per view for every MF.
TEST(PoseRefinement, OneViewObservationsDetermineThePose) {
  const StereoRig rig = defaultSspmeRig();
  const Points3 ref = panel();
  RigidTransform truth{Eigen::AngleAxisd(0.08, Vec3(0.1, 1, 0).normalized()).toRotationMatrix(),
                       Vec3(0.04, -0.01, -0.05)};
  Views v = project(rig, truth.applyAll(ref));
  const Views exact = v;
  PoseObservations obs{{0, 5, 1, 2, 3}, {0, 5, 6, 7, 8}};
  for (int k : {6, 7, 8, 4, 9}) v.left[size_t(k)] += Vec2(20, -7);
  for (int k : {1, 2, 3, 4, 9}) v.right[size_t(k)] += Vec2(-18, 9);
  const PoseRefinement r = refinePoseByReprojection(rig, ref, v.left, v.right, obs, RigidTransform{});
  EXPECT_LT(angleDeg(r.reference_to_current.R, truth.R), 1e-6);
  EXPECT_LT((r.reference_to_current.t - truth.t).norm(), 1e-7);
  EXPECT_LT(r.rms_px, 1e-6);
  for (int k : {0, 5}) EXPECT_LT(r.residual_px[size_t(k)], 1e-6) << "MF " << k;
  for (int k : {1, 2, 3}) {
    EXPECT_LT(r.residual_left_px[size_t(k)], 1e-6) << "MF " << k;
    EXPECT_NEAR(r.residual_right_px[size_t(k)], (v.right[size_t(k)] - exact.right[size_t(k)]).norm(), 1e-6);
    EXPECT_EQ(r.residual_px[size_t(k)], r.residual_right_px[size_t(k)]);
  }
  // A wrong one-view observation (a corner away) is down-weighted, not fitted.
  obs.right.push_back(4);
  const PoseRefinement w = refinePoseByReprojection(rig, ref, v.left, v.right, obs, RigidTransform{});
  EXPECT_GT(w.residual_right_px[4], 15.0);
  for (int k : {0, 1, 2, 3, 5}) EXPECT_LT(w.residual_left_px[size_t(k)], 1.0) << "MF " << k;
  // Fewer than 3 distinct MFs: the initial pose comes back.
  const PoseRefinement few =
      refinePoseByReprojection(rig, ref, v.left, v.right, PoseObservations{{0, 5}, {0, 5}}, RigidTransform{});
  EXPECT_EQ(few.reference_to_current.t, Vec3::Zero());
  EXPECT_EQ(few.reference_to_current.R, Mat3::Identity());
}

}  // namespace
}  // namespace pm
