// Object detection per frame pair at 640x480 (issue 5 target: <= 1 ms), on the synthetic station
// of the set-up tests, panel 5 cm before its init pose (not yet detected). Baseline in the same
// run: the thesis' signatures alone (ObjectDetector::process) vs. the sequence detector with the
// arrival rule (ArrivalDetector: signatures + per-MF ZNCC offset in both views, with and without
// the rig's rigid MF consensus). The per-MF
// searches alone: bestZncc (direct, exact integer correlation) vs. the cv::matchTemplate +
// minMaxLoc it replaced, on the half-resolution (10x10 in 42x42) and full-resolution (21x21 in
// 25x25) windows of the arrival rule at +-32 px.

#include <cmath>

#include <benchmark/benchmark.h>

#include "bench/one_core_main.h"
#include <opencv2/imgproc.hpp>

#include "engine/tracking/arrival_trajectory.h"
#include "engine/tracking/object_detector.h"
#include "engine/tracking/zncc_peak.h"
#include "engine/tracking/setup_controller.h"
#include "tests/engine/tracking/setup_scene.h"

namespace {

struct State {
  pm::test::SetupScene scene;
  pm::InitializationData init;
  pm::test::SetupFrame arriving;
  State() {
    const auto f = scene.render(pm::test::SetupScene::initPose());
    auto r = pm::runSetup({"door", f.left, f.right, scene.background(0), scene.background(1), f.mf_left}, scene.rig());
    if (!r.ok()) std::abort();
    init = r->data;
    arriving = scene.render(pm::test::SetupScene::arrivalPose(0.0, 0.0, -0.05));
  }
};
State& state() {
  static State s;
  return s;
}

void BM_Detection_SignaturesOnly(benchmark::State& st) {
  auto& s = state();
  auto det = pm::ObjectDetector::create(s.init);
  for (auto _ : st) benchmark::DoNotOptimize(det->process(s.arriving.left, s.arriving.right));
}
BENCHMARK(BM_Detection_SignaturesOnly)->Unit(benchmark::kMicrosecond);

void BM_Detection_WithArrivalRule(benchmark::State& st) {
  auto& s = state();
  pm::DetectionOptions o;
  o.arrival_search_px = int(st.range(0));
  auto created = pm::ObjectDetector::create(s.init, o);
  // rig 1: as the track pipeline runs it, with the stereo rig (rigid MF consensus, arrival_trajectory.h).
  pm::ArrivalDetector det = st.range(1) ? pm::ArrivalDetector(std::move(*created), s.scene.rig())
                                        : pm::ArrivalDetector(std::move(*created));
  double t = 0.0;
  for (auto _ : st) benchmark::DoNotOptimize(det.process(s.arriving.left, s.arriving.right, t += 0.1));
}
BENCHMARK(BM_Detection_WithArrivalRule)
    ->ArgsProduct({{48, 32, 16}, {1, 0}})
    ->ArgNames({"search_px", "rig"})
    ->Unit(benchmark::kMicrosecond);

// One MF's search window and template, cut from the bench frames at the first MF.
struct Search {
  cv::Mat window, templ;
};
Search search(bool half_res) {
  auto& s = state();
  const cv::Rect r = s.init.patch_rects_left[0];
  if (!half_res) {
    const cv::Rect w = cv::Rect(r.x - 2, r.y - 2, r.width + 4, r.height + 4) & cv::Rect(0, 0, 640, 480);
    return {s.arriving.left(w).clone(), s.init.init_left(r).clone()};
  }
  cv::Mat half, init_half;
  cv::pyrDown(s.arriving.left, half);
  cv::pyrDown(s.init.init_left, init_half);
  const cv::Rect rh(r.x / 2, r.y / 2, r.width / 2, r.height / 2);
  const cv::Rect w = cv::Rect(rh.x - 16, rh.y - 16, rh.width + 32, rh.height + 32) & cv::Rect(0, 0, half.cols, half.rows);
  return {half(w).clone(), init_half(rh).clone()};
}

void BM_MfSearch_BestZncc(benchmark::State& st) {
  const Search s = search(st.range(0) != 0);
  const pm::ZnccTemplate t(s.templ);
  for (auto _ : st) benchmark::DoNotOptimize(pm::bestZncc(s.window, t));
}
BENCHMARK(BM_MfSearch_BestZncc)->Arg(1)->Arg(0)->ArgName("half_res")->Unit(benchmark::kMicrosecond);

void BM_MfSearch_MatchTemplate(benchmark::State& st) {
  const Search s = search(st.range(0) != 0);
  cv::Mat res;
  for (auto _ : st) {
    cv::matchTemplate(s.window, s.templ, res, cv::TM_CCOEFF_NORMED);
    cv::patchNaNs(res, 0.0);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(res, nullptr, &best, nullptr, &at);
    benchmark::DoNotOptimize(best);
  }
}
BENCHMARK(BM_MfSearch_MatchTemplate)->Arg(1)->Arg(0)->ArgName("half_res")->Unit(benchmark::kMicrosecond);

// The closest-approach prediction alone at its computation bound (max_frames present frames of 10
// MFs per view), per frame: one frame's consensus plus the fit of every stored frame.
void BM_ArrivalTrajectory_AddAndPredict(benchmark::State& st) {
  auto& s = state();
  pm::ArrivalTrajectory traj(s.init.mf_left, s.init.mf_right);
  const size_t n = s.init.mf_left.size();
  std::vector<pm::Vec2> off(n);
  std::vector<char> matched(n, 1);
  double t = 0.0;
  auto frame = [&] {
    t += 1.0 / 30.0;
    for (size_t i = 0; i < n; ++i) off[i] = pm::Vec2(std::round(-30.0 + 5.5 * t + 0.04 * double(i)), -2.0);
    traj.add(t, off, matched, off, matched);
  };
  for (int k = 0; k < pm::ArrivalTrajectoryOptions{}.max_frames; ++k) frame();
  for (auto _ : st) {
    frame();
    benchmark::DoNotOptimize(traj.predict(t));
  }
}
BENCHMARK(BM_ArrivalTrajectory_AddAndPredict)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) { return pm::bench::runOnOneCore(argc, argv); }
