#include <random>

#include <gtest/gtest.h>

#include "engine/geometry/normalization.h"

namespace pm {
namespace {

TEST(Normalization, CentroidAtOriginMeanDistanceSqrt2) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  Points3 p(3, 12);
  for (int i = 0; i < 12; ++i) p.col(i) = Vec3(u(rng) + 5, u(rng), 3 * u(rng) + 3);
  auto n = normalizeCloud(p);
  ASSERT_TRUE(n.ok());
  EXPECT_LT(n->points.rowwise().mean().norm(), 1e-12);
  EXPECT_NEAR(n->points.colwise().norm().mean(), std::sqrt(2.0), 1e-12);
  // The transform is invertible: x = centroid + normalized / scale.
  const Points3 back = (n->points / n->scale).colwise() + n->centroid;
  EXPECT_LT((back - p).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Normalization, RejectsCoincidentAndNonFinitePoints) {
  EXPECT_FALSE(normalizeCloud(Points3::Ones(3, 5)).ok());
  Points2 p = Points2::Random(2, 4);
  p(0, 2) = std::nan("");
  EXPECT_FALSE(normalizePoints(p).ok());
  EXPECT_FALSE(normalizePoints(Points2::Random(2, 1)).ok());
  EXPECT_TRUE(normalizePoints(Points2::Random(2, 4)).ok());
}

}  // namespace
}  // namespace pm
