#include <random>

#include <gtest/gtest.h>

#include "engine/geometry/error_measures.h"
#include "engine/geometry/rigid_motion.h"

namespace pm {
namespace {

Mat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Points3 randomCloud(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Points3 p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = Vec3(u(rng), u(rng), 3.0 + u(rng));
  return p;
}

class RigidMotionMethods : public ::testing::TestWithParam<MotionMethod> {};

TEST_P(RigidMotionMethods, RecoversRandomMotionsExactly) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const RigidTransform truth{randomRotation(rng), Vec3(0.3, -0.2, 0.1) * (trial % 5)};
    const Points3 a = randomCloud(rng, 10);
    auto est = estimateRigidMotion(a, truth.applyAll(a), GetParam());
    ASSERT_TRUE(est.ok()) << est.message();
    EXPECT_LT((est->R - truth.R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((est->t - truth.t).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(est->R.determinant(), 1.0, 1e-12);
  }
}

TEST_P(RigidMotionMethods, ErrorGrowsWithNoise) {
  std::mt19937 rng(9);
  const RigidTransform truth{Eigen::AngleAxisd(0.05, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix(),
                             Vec3(0.02, 0.001, -0.003)};
  double previous = 0.0;
  for (double sigma : {1e-4, 1e-3, 1e-2}) {
    std::normal_distribution<double> noise(0.0, sigma);
    double sum = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      const Points3 a = randomCloud(rng, 10);
      Points3 b = truth.applyAll(a);
      for (long i = 0; i < b.size(); ++i) b.data()[i] += noise(rng);
      auto est = estimateRigidMotion(a, b, GetParam());
      ASSERT_TRUE(est.ok());
      sum += (est->t - truth.t).norm();
    }
    const double mean = sum / 200;
    // A least-squares estimate's error scales linearly with the noise: 10x noise, ~10x error.
    EXPECT_GT(mean, 3.0 * previous);
    EXPECT_LT(mean, 5.0 * sigma);
    previous = mean;
  }
}

TEST_P(RigidMotionMethods, RejectsDegenerateInput) {
  const MotionMethod m = GetParam();
  Points3 two(3, 2);
  two << 0, 1, 0, 0, 3, 3;
  EXPECT_FALSE(estimateRigidMotion(two, two, m).ok());
  Points3 line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Vec3(0.1 * i, 0.2 * i, 3.0 + 0.05 * i);
  auto r = estimateRigidMotion(line, line, m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("line"), std::string::npos) << r.message();
  Points3 same = Points3::Constant(3, 4, 1.0);
  EXPECT_FALSE(estimateRigidMotion(same, same, m).ok());
  std::mt19937 rng(1);
  Points3 a = randomCloud(rng, 6);
  Points3 b = a;
  b(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(estimateRigidMotion(a, b, m).ok());
  b = a;
  b(2, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(estimateRigidMotion(a, b, m).ok());
  EXPECT_FALSE(estimateRigidMotion(a, a.leftCols(5), m).ok());
}

INSTANTIATE_TEST_SUITE_P(Methods, RigidMotionMethods,
                         ::testing::Values(MotionMethod::Arun, MotionMethod::KuangLiu));

TEST(RigidMotion, ArunHandlesTheReflectionCase) {
  // Coplanar points (4 corners of a flat panel): the cross-covariance has a zero singular value,
  // and a naive V U^T may be a reflection. The answer must still be the true rotation.
  Points3 a(3, 4);
  a << 0, 1, 1, 0, 0, 0, 1, 1, 3, 3, 3, 3;
  const RigidTransform truth{Eigen::AngleAxisd(2.5, Vec3(1, 1, 0).normalized()).toRotationMatrix(),
                             Vec3(0.1, 0.2, 0.3)};
  auto est = estimateRigidArun(a, truth.applyAll(a));
  ASSERT_TRUE(est.ok());
  EXPECT_NEAR(est->R.determinant(), 1.0, 1e-12);
  EXPECT_LT((est->R - truth.R).norm(), 1e-10);
  // A mirrored target has no proper rotation that fits; Arun must still return a rotation.
  std::mt19937 rng(2);
  const Points3 solid = randomCloud(rng, 6);
  Points3 b = solid;
  b.row(0) *= -1;
  auto mirrored = estimateRigidArun(solid, b);
  ASSERT_TRUE(mirrored.ok());
  EXPECT_NEAR(mirrored->R.determinant(), 1.0, 1e-12);
}

TEST(RigidMotion, ArunIsMoreAccurateThanKuangLiuOnNoisyClouds) {
  // Thesis Table 5.1: Arun's method beats Kuang-Liu's on every axis.
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 2e-3);
  const RigidTransform truth{Eigen::AngleAxisd(0.01, Vec3::UnitY()).toRotationMatrix(),
                             Vec3(0.01, 0, 0)};
  double arun = 0, kl = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Points3 a = randomCloud(rng, 10);
    Points3 b = truth.applyAll(a);
    for (long i = 0; i < b.size(); ++i) b.data()[i] += noise(rng);
    const Points3 pa = estimateRigidArun(a, b)->applyAll(a);
    const Points3 pk = estimateRigidKuangLiu(a, b)->applyAll(a);
    arun += axisErrors<3>(pa, truth.applyAll(a)).rmse_norm;
    kl += axisErrors<3>(pk, truth.applyAll(a)).rmse_norm;
  }
  EXPECT_LT(arun, kl);
}

TEST(ErrorMeasures, MaxAbsAndRmsePerAxis) {
  Points3 est(3, 2), truth = Points3::Zero(3, 2);
  est << 1, -3, 0, 4, 2, 2;
  const auto e = axisErrors<3>(est, truth);
  EXPECT_EQ(e.count, 2);
  EXPECT_DOUBLE_EQ(e.max_abs.x(), 3.0);
  EXPECT_DOUBLE_EQ(e.max_abs.y(), 4.0);
  EXPECT_DOUBLE_EQ(e.rmse.x(), std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(e.rmse.y(), std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(e.rmse.z(), 2.0);
  est(0, 1) = std::nan("");
  EXPECT_EQ(axisErrors<3>(est, truth).count, 1);
}

}  // namespace
}  // namespace pm
