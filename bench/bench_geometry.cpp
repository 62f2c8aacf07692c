// Geometry core costs per call. Baseline in the same run: a bare 4x4 SVD, the kernel of
// linear triangulation, so the ratios are machine-independent.

#include <random>

#include <benchmark/benchmark.h>
#include <Eigen/SVD>

#include "engine/geometry/epipolar.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"
#include "engine/station/default_rigs.h"

namespace {

void BM_Baseline_Svd4x4(benchmark::State& st) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Random();
  for (auto _ : st) {
    Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    benchmark::DoNotOptimize(svd.matrixV());
  }
}
BENCHMARK(BM_Baseline_Svd4x4);

void BM_TriangulateLinear(benchmark::State& st) {
  const auto rig = pm::defaultSspmeRig();
  const pm::Vec3 X(0.1, 0.2, 3.1);
  const pm::Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X)), xr = rig.right.projectIdeal(X);
  for (auto _ : st) benchmark::DoNotOptimize(pm::triangulateLinear(rig, xl, xr));
}
BENCHMARK(BM_TriangulateLinear);

void BM_TriangulateMidPoint(benchmark::State& st) {
  const auto rig = pm::defaultSspmeRig();
  const pm::Vec3 X(0.1, 0.2, 3.1);
  const pm::Vec2 xl = rig.left.projectIdeal(rig.right_to_left.apply(X)), xr = rig.right.projectIdeal(X);
  for (auto _ : st) benchmark::DoNotOptimize(pm::triangulateMidPoint(rig, xl, xr));
}
BENCHMARK(BM_TriangulateMidPoint);

void BM_SampsonTwice(benchmark::State& st) {
  const auto rig = pm::defaultSspmeRig();
  const pm::Mat3 F = rig.fundamental();
  for (auto _ : st) {
    pm::Vec2 xl(300.3, 200.7), xr(280.1, 201.9);
    pm::sampsonCorrect(F, xl, xr, 2);
    benchmark::DoNotOptimize(xl);
  }
}
BENCHMARK(BM_SampsonTwice);

void BM_Arun(benchmark::State& st) {
  std::mt19937 rng(1);
  pm::Points3 a = pm::Points3::Random(3, st.range(0));
  const pm::RigidTransform T{Eigen::AngleAxisd(0.1, pm::Vec3::UnitY()).toRotationMatrix(), pm::Vec3(0.01, 0, 0)};
  const pm::Points3 b = T.apply(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::estimateRigidArun(a, b));
}
BENCHMARK(BM_Arun)->Arg(10)->Arg(20)->Arg(40);

void BM_KuangLiu(benchmark::State& st) {
  pm::Points3 a = pm::Points3::Random(3, st.range(0));
  const pm::RigidTransform T{Eigen::AngleAxisd(0.1, pm::Vec3::UnitY()).toRotationMatrix(), pm::Vec3(0.01, 0, 0)};
  const pm::Points3 b = T.apply(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::estimateRigidKuangLiu(a, b));
}
BENCHMARK(BM_KuangLiu)->Arg(10)->Arg(20)->Arg(40);

}  // namespace

BENCHMARK_MAIN();
