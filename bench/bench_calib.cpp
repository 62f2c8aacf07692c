// Calibration costs. The SLS link runs on-line for every panel (thesis 6.2.2: "a few
// milliseconds"); the rest runs once at installation. Baseline in the same run: one Arun fit
// on 10 points (the link's kernel), so the ratios are machine-independent.

#include <random>

#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "engine/calib/sls_link.h"
#include "engine/calib/sls_link_session.h"
#include "engine/calib/sls_mf_matching.h"
#include "engine/calib/view_rejection.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/station/default_rigs.h"

namespace {

pm::Points3 cloud(long n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  pm::Points3 p(3, n);
  for (long i = 0; i < n; ++i) p.col(i) << U(rng), U(rng), 1.4 + 0.1 * U(rng);
  return p;
}

const pm::RigidTransform kQ{Eigen::AngleAxisd(0.3, pm::Vec3(0.1, 1, 0.2).normalized()).toRotationMatrix(),
                            pm::Vec3(0.2, -0.1, 1.7)};

void BM_Baseline_Arun10(benchmark::State& st) {
  const auto a = cloud(10, 1);
  const auto b = kQ.applyAll(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::estimateRigidArun(a, b));
}
BENCHMARK(BM_Baseline_Arun10);

void BM_SlsLinkArun10(benchmark::State& st) {
  const auto a = cloud(10, 1);
  const auto b = kQ.applyAll(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::calib::estimateSlsLink(a, b));
}
BENCHMARK(BM_SlsLinkArun10);

void BM_SlsLinkThreePoint10(benchmark::State& st) {
  const auto a = cloud(10, 1);
  const auto b = kQ.applyAll(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::calib::estimateSlsLinkThreePoint(a, b));
}
BENCHMARK(BM_SlsLinkThreePoint10);

void BM_SlsTriangulate10(benchmark::State& st) {
  const auto rig = pm::defaultSlsRig();
  const auto X = cloud(10, 2);
  pm::Points2 l(2, 10), r(2, 10);
  const auto to_rig = rig.right_to_left.inverse();
  for (long i = 0; i < 10; ++i) {
    l.col(i) = rig.left.project(X.col(i));
    r.col(i) = rig.right.project(to_rig.apply(X.col(i)));
  }
  for (auto _ : st) benchmark::DoNotOptimize(pm::calib::triangulateSlsMfs(rig, l, r));
}
BENCHMARK(BM_SlsTriangulate10);

// A synthetic 1392x1040 SLS pair: dark squares on grey whose top-left corners are 10 points
// 1.4 m in front of the SLS left camera, drawn at their projections in each view, blurred.
struct SlsPair {
  pm::StereoRig rig = pm::defaultSlsRig();
  cv::Mat left, right;
  std::vector<pm::Vec2> clicks;
  pm::Points3 mf_sls_left{3, 10};
};
SlsPair slsPair() {
  SlsPair p;
  const auto to_rig = p.rig.right_to_left.inverse();
  p.left = cv::Mat(p.rig.left.height, p.rig.left.width, CV_8U, cv::Scalar(150));
  p.right = p.left.clone();
  for (int i = 0; i < 10; ++i) {
    const pm::Vec3 X(-0.35 + 0.075 * i, -0.1 + 0.03 * (i % 3), 1.4);
    p.mf_sls_left.col(i) = X;
    const pm::Vec2 l = p.rig.left.project(X), r = p.rig.right.project(to_rig.apply(X));
    cv::rectangle(p.left, cv::Rect(int(l.x()), int(l.y()), 40, 40), cv::Scalar(60), cv::FILLED);
    cv::rectangle(p.right, cv::Rect(int(r.x()), int(r.y()), 40, 40), cv::Scalar(60), cv::FILLED);
    p.clicks.emplace_back(int(l.x()) + 1.5, int(l.y()) - 1.0);  // near the square's top-left corner
  }
  cv::GaussianBlur(p.left, p.left, cv::Size(5, 5), 0.8);
  cv::GaussianBlur(p.right, p.right, cv::Size(5, 5), 0.8);
  return p;
}

// The SLS pair's MF matching (refinement, LK both ways, refinement, checks) for 10 MFs.
// variant 0: the default; 1: without the round-hole test of refineMfs (hole_centre_refinement.h),
// its share of the cost (every MF here is a corner, so the test rejects each one).
void BM_SlsMatch10(benchmark::State& st) {
  const SlsPair p = slsPair();
  pm::calib::SlsMatchingOptions o;
  o.refinement.hole_centre.enabled = st.range(0) == 0;
  int matched = 0;
  for (auto _ : st) {
    auto m = pm::calib::matchSlsMfs(p.left, p.right, p.clicks, p.rig, o);
    matched = m.ok() ? m->matchedCount() : -1;
    benchmark::DoNotOptimize(matched);
  }
  st.counters["matched"] = matched;  // 10 when the synthetic pair is matched as intended
}
BENCHMARK(BM_SlsMatch10)->Arg(0)->Arg(1)->ArgName("variant")->Unit(benchmark::kMillisecond);

// The whole per-panel link from the SLS images (runSlsLink): matching, SLS triangulation, Arun
// and the three-point variant, with the SSPME MFs given (the re-initialized ones).
void BM_SlsLinkSession10(benchmark::State& st) {
  const SlsPair p = slsPair();
  const pm::Points3 camR = kQ.applyAll(p.mf_sls_left);
  int used = 0;
  for (auto _ : st) {
    auto r = pm::calib::runSlsLink(p.left, p.right, p.clicks, p.rig, camR);
    used = r.ok() ? int(r->mfs.size()) : -1;
    benchmark::DoNotOptimize(used);
  }
  st.counters["mfs"] = used;
}
BENCHMARK(BM_SlsLinkSession10)->Unit(benchmark::kMillisecond);

// The robot calibration's amalgamated fit: 15 poses x 54 corners.
void BM_RobotArun810(benchmark::State& st) {
  const auto a = cloud(810, 3);
  const auto b = kQ.applyAll(a);
  for (auto _ : st) benchmark::DoNotOptimize(pm::estimateRigidArun(a, b));
}
BENCHMARK(BM_RobotArun810);

}  // namespace

BENCHMARK_MAIN();
