// Fusion of a re-initialized MF's triangulation with the set-up's 3D MF moved by the
// re-initialization's motion (setup_depth_fusion.h; off by default, ReinitializationOptions).
#include <cmath>

#include <gtest/gtest.h>

#include "engine/station/default_rigs.h"
#include "engine/tracking/setup_depth_fusion.h"

namespace pm {
namespace {

RigidTransform yawAbout(const Vec3& centre, double deg) {
  const double a = deg * M_PI / 180.0;
  Mat3 R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return {R, centre - R * centre};
}

// A point's error along its own viewing ray (a disparity error) is what a stereo pair measures
// worst: its information along the ray is far below the lateral one.
TEST(SetupDepthFusion, InformationIsWeakestAlongTheViewingRay) {
  const StereoRig rig = defaultSspmeRig();
  const Vec3 x(0.1, -0.05, 3.1);
  const Mat3 info = stereoPointInformation(rig, x, 0.3);
  const Vec3 ray = x.normalized();
  const Vec3 lateral = ray.cross(Vec3::UnitY()).normalized();
  EXPECT_GT(lateral.dot(info * lateral), 50.0 * ray.dot(info * ray));
}

// Same pose, equal noise: the fused point is the mean of the two estimates.
TEST(SetupDepthFusion, AveragesTwoEstimatesOfEqualWeightAtTheSamePose) {
  const StereoRig rig = defaultSspmeRig();
  const Vec3 truth(0.1, -0.05, 3.1);
  const Vec3 a = truth + Vec3(0, 0, 0.006), b = truth - Vec3(0, 0, 0.002);
  const Vec3 f = fuseWithSetupPoint(rig, a, 0.35, b, 0.35, RigidTransform{});
  EXPECT_LE((f - 0.5 * (a + b)).norm(), 1e-4);
}

// A panel turned by 30 deg since set-up: the set-up point's depth error, moved by the motion,
// lies across the current viewing ray, where the current triangulation is precise, and vice
// versa; the fused point is much closer to the truth than either.
TEST(SetupDepthFusion, EachEstimateFixesTheOtherOnATurnedPanel) {
  const StereoRig rig = defaultSspmeRig();
  const Vec3 centre(0.0, 0.0, 3.1);
  const RigidTransform motion = yawAbout(centre, 30.0);
  const Vec3 setup_truth(0.15, -0.05, 3.1);
  const Vec3 now_truth = motion.apply(setup_truth);
  const Vec3 setup = setup_truth + 0.008 * setup_truth.normalized();  // 8 mm along its ray
  const Vec3 now = now_truth - 0.008 * now_truth.normalized();
  const Vec3 f = fuseWithSetupPoint(rig, now, 0.35, setup, 0.35, motion);
  EXPECT_LE((f - now_truth).norm(), 0.25 * (now - now_truth).norm());
  // Not finite or behind the camera: the measured point is returned.
  const Vec3 nan = Vec3::Constant(std::nan(""));
  EXPECT_EQ(fuseWithSetupPoint(rig, now, 0.35, nan, 0.35, motion), now);
}

}  // namespace
}  // namespace pm
