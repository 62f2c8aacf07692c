#include <random>

#include <gtest/gtest.h>

#include "engine/geometry/epipolar.h"
#include "engine/geometry/triangulation.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

// Random points in the working volume of the SSPME (a panel 3.1 m away, 1.2 x 0.8 m).
Points3 workingVolume(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> x(-0.6, 0.6), y(-0.4, 0.4), z(2.8, 3.4);
  Points3 p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = Vec3(x(rng), y(rng), z(rng));
  return p;
}

TEST(Triangulation, NoiseFreeBothMethodsBackProjectExactlyAndAgree) {
  const StereoRig rig = defaultSspmeRig();
  std::mt19937 rng(7);
  const Points3 X = workingVolume(rng, 200);
  for (long i = 0; i < X.cols(); ++i) {
    const Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X.col(i)));
    const Vec2 xr = rig.right.projectIdeal(X.col(i));
    auto lin = triangulateLinear(rig, xl, xr);
    auto mid = triangulateMidPoint(rig, xl, xr);
    ASSERT_TRUE(lin.ok()) << lin.message();
    ASSERT_TRUE(mid.ok()) << mid.message();
    const auto e_lin = backProjectionError(rig, *lin, xl, xr);
    const auto e_mid = backProjectionError(rig, *mid, xl, xr);
    EXPECT_LT(e_lin.left_px, 1e-9);
    EXPECT_LT(e_lin.right_px, 1e-9);
    EXPECT_LT(e_mid.left_px, 1e-9);
    EXPECT_LT(e_mid.right_px, 1e-9);
    EXPECT_LT((*lin - *mid).norm(), 1e-9);
    EXPECT_LT((*lin - X.col(i)).norm(), 1e-9);
  }
}

TEST(Triangulation, SampsonThenLinearMatchesMidPointOnNoisyMatches) {
  // Thesis 5.3: Sampson-corrected linear triangulation gives results like the mid-point method.
  const StereoRig rig = defaultSspmeRig();
  const Mat3 F = rig.fundamental();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Points3 X = workingVolume(rng, 100);
  for (long i = 0; i < X.cols(); ++i) {
    Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X.col(i))) + Vec2(noise(rng), noise(rng));
    Vec2 xr = rig.right.projectIdeal(X.col(i)) + Vec2(noise(rng), noise(rng));
    sampsonCorrect(F, xl, xr, 2);
    auto lin = triangulateLinear(rig, xl, xr);
    auto mid = triangulateMidPoint(rig, xl, xr);
    ASSERT_TRUE(lin.ok() && mid.ok());
    // After the correction the rays intersect, so both methods find the same point.
    EXPECT_LT((*lin - *mid).norm(), 1e-6);
    // 0.5 px at 3.1 m with a 44.5 cm baseline is within ~2 cm of depth.
    EXPECT_LT((*lin - X.col(i)).norm(), 0.05);
  }
}

TEST(Triangulation, RejectsParallelRaysNaNAndPointsBehind) {
  const StereoRig rig = defaultSspmeRig();
  // The same pixel direction in both cameras of a rig with parallel axes: rays never meet.
  StereoRig parallel = rig;
  parallel.right_to_left.R = Mat3::Identity();
  parallel.left.K = parallel.right.K;
  const Vec2 c = parallel.right.K.block<2, 1>(0, 2);
  EXPECT_FALSE(triangulateLinear(parallel, c, c).ok());
  EXPECT_FALSE(triangulateMidPoint(parallel, c, c).ok());
  const Vec2 nan(std::nan(""), 1.0);
  EXPECT_FALSE(triangulateLinear(rig, nan, c).ok());
  EXPECT_FALSE(triangulateMidPoint(rig, c, nan).ok());
  // A point behind both cameras projects to valid-looking pixels but must be rejected.
  const Vec3 behind(0.1, 0.05, -3.0);
  const Vec2 xl = (rig.left.K * (rig.right_to_left.apply(behind))).hnormalized();
  const Vec2 xr = (rig.right.K * behind).hnormalized();
  auto lin = triangulateLinear(rig, xl, xr);
  ASSERT_FALSE(lin.ok());
  EXPECT_NE(lin.message().find("behind"), std::string::npos);
  EXPECT_FALSE(triangulateMidPoint(rig, xl, xr).ok());
}

}  // namespace
}  // namespace pm
