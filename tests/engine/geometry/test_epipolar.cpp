#include <random>

#include <gtest/gtest.h>

#include "engine/geometry/epipolar.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

TEST(Epipolar, FundamentalFromCalibrationAnnihilatesTrueMatches) {
  const StereoRig rig = defaultSspmeRig();
  const Mat3 F = rig.fundamental();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 100; ++i) {
    const Vec3 X(u(rng), u(rng), 3.1 + u(rng));
    const Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X));
    const Vec2 xr = rig.right.projectIdeal(X);
    // Relative to the size of the terms (|x| ~ 500, |F| ~ 1e-3 ... 1) this is round-off.
    EXPECT_LT(std::abs(epipolarResidual(F, xl, xr)), 1e-12);
    const auto d = epipolarDistances(F, xl, xr);
    EXPECT_LT(d.left_px, 1e-9);
    EXPECT_LT(d.right_px, 1e-9);
  }
}

TEST(Epipolar, DistanceToLineMatchesAGeometricConstruction) {
  const StereoRig rig = defaultSspmeRig();
  const Mat3 F = rig.fundamental();
  const Vec3 X(0.1, -0.2, 3.0);
  const Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X));
  const Vec2 xr = rig.right.projectIdeal(X);
  // Move the left point by 2 px along the normal of its epipolar line.
  const Vec3 line = F * xr.homogeneous();
  const Vec2 normal = line.head<2>().normalized();
  const auto d = epipolarDistances(F, xl + 2.0 * normal, xr);
  EXPECT_NEAR(d.left_px, 2.0, 1e-9);
}

TEST(Epipolar, TwoSampsonStepsReachRoundOffAndMoveLessThanTheNoise) {
  const StereoRig rig = defaultSspmeRig();
  const Mat3 F = rig.fundamental();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, 1.0);
  double max_after_one = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 X(u(rng), u(rng), 3.1 + u(rng));
    const Vec2 tl = rig.left.projectIdeal(rig.right_to_left.apply(X));
    const Vec2 tr = rig.right.projectIdeal(X);
    const Vec2 nl(noise(rng), noise(rng)), nr(noise(rng), noise(rng));
    Vec2 xl = tl + nl, xr = tr + nr;
    const double before = std::abs(epipolarResidual(F, xl, xr));
    Vec2 l1 = xl, r1 = xr;
    sampsonCorrect(F, l1, r1, 1);
    max_after_one = std::max(max_after_one, std::abs(epipolarResidual(F, l1, r1)));
    sampsonCorrect(F, xl, xr, 2);
    EXPECT_LT(std::abs(epipolarResidual(F, xl, xr)), 1e-12) << "before: " << before;
    // The correction is the smallest move onto the epipolar variety, so it cannot exceed the
    // noise that took the points off it.
    const double moved = std::hypot((xl - (tl + nl)).norm(), (xr - (tr + nr)).norm());
    EXPECT_LE(moved, std::hypot(nl.norm(), nr.norm()) + 1e-9);
  }
  EXPECT_GT(max_after_one, 0.0);
}

}  // namespace
}  // namespace pm
