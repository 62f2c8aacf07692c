// Object detection per frame pair at 640x480 (issue 5 target: <= 1 ms), on the synthetic station
// of the set-up tests, panel 5 cm before its init pose (not yet detected). Baseline in the same
// run: the thesis' signatures alone (ObjectDetector::process) vs. the sequence detector with the
// arrival rule (ArrivalDetector: signatures + per-MF ZNCC offset in both views, with and without
// the rig's rigid MF consensus). The per-MF
// searches alone: bestZncc (direct, exact integer correlation; its AVX2, 128-bit and scalar
// kernels, bit-identical) vs. the cv::matchTemplate + minMaxLoc it replaced, on the half-
// resolution (10x10 in 58x58 at the default +-48 px, 42x42 at +-32 px) and full-resolution
// (21x21 in 25x25) windows of the arrival rule.
// BM_Detection_Arrival_Sequence: the steady state of a real arrival, frame after frame of a
// panel crossing the search window (11 px per frame, as at 0.5 Hz) with the trajectory growing
// from empty, instead of one frame repeated (whose trajectory stays at its max_frames bound).

#include <cmath>
#include <memory>
#include <vector>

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
  std::vector<pm::test::SetupFrame> sequence[2];  // straight; turned 20 deg (see BM_Detection_Arrival_Sequence)
  State() {
    const auto f = scene.render(pm::test::SetupScene::initPose());
    auto r = pm::runSetup({"door", f.left, f.right, scene.background(0), scene.background(1), f.mf_left}, scene.rig());
    if (!r.ok()) std::abort();
    init = r->data;
    arriving = scene.render(pm::test::SetupScene::arrivalPose(0.0, 0.0, -0.05));
    // 3 cm (11 px) per frame along the conveyor, from 15 cm before the init pose to 3 cm past it.
    for (int k = 0; k <= 6; ++k) {
      sequence[0].push_back(scene.render(pm::test::SetupScene::arrivalPose(0.0, 0.0, -0.15 + 0.03 * k)));
      sequence[1].push_back(scene.render(pm::test::SetupScene::arrivalPose(20.0, 0.0, -0.15 + 0.03 * k)));
    }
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
    ->ArgsProduct({{64, 48, 32, 16}, {1, 0}})
    ->ArgNames({"search_px", "rig"})
    ->Unit(benchmark::kMicrosecond);

// Per frame of an arrival sequence (arg turned: 0 straight, 1 turned 20 deg), with the rig, at
// the default options; the detector restarts (untimed) after the sequence's last frame.
void BM_Detection_Arrival_Sequence(benchmark::State& st) {
  auto& s = state();
  const std::vector<pm::test::SetupFrame>& seq = s.sequence[st.range(0)];
  auto created = pm::ObjectDetector::create(s.init);
  const pm::ObjectDetector base = std::move(*created);
  auto det = std::make_unique<pm::ArrivalDetector>(base, s.scene.rig());
  size_t k = 0;
  for (auto _ : st) {
    if (k == seq.size()) {
      st.PauseTiming();
      det = std::make_unique<pm::ArrivalDetector>(base, s.scene.rig());
      k = 0;
      st.ResumeTiming();
    }
    benchmark::DoNotOptimize(det->process(seq[k].left, seq[k].right, 2.0 * double(k)));
    ++k;
  }
}
BENCHMARK(BM_Detection_Arrival_Sequence)->Arg(0)->Arg(1)->ArgName("turned")->Unit(benchmark::kMicrosecond);

// One MF's search window and template, cut from the bench frames at the first MF.
struct Search {
  cv::Mat window, templ;
};
Search search(bool half_res, int search_px) {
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
  const int rh_px = (search_px + 1) / 2;
  const cv::Rect w = cv::Rect(rh.x - rh_px, rh.y - rh_px, rh.width + 2 * rh_px, rh.height + 2 * rh_px) &
                     cv::Rect(0, 0, half.cols, half.rows);
  return {half(w).clone(), init_half(rh).clone()};
}

// kernel: 0 Auto (AVX2 here), 1 Simd128, 2 Scalar (pm::ZnccKernel).
void BM_MfSearch_BestZncc(benchmark::State& st) {
  const Search s = search(st.range(0) != 0, int(st.range(1)));
  const pm::ZnccTemplate t(s.templ);
  const auto kernel = static_cast<pm::ZnccKernel>(st.range(2));
  for (auto _ : st) benchmark::DoNotOptimize(pm::bestZncc(s.window, t, kernel));
}
BENCHMARK(BM_MfSearch_BestZncc)
    ->Args({1, 48, 0})->Args({1, 48, 1})->Args({1, 48, 2})->Args({1, 32, 0})->Args({0, 48, 0})
    ->ArgNames({"half_res", "search_px", "kernel"})
    ->Unit(benchmark::kMicrosecond);

void BM_MfSearch_MatchTemplate(benchmark::State& st) {
  const Search s = search(st.range(0) != 0, int(st.range(1)));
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
BENCHMARK(BM_MfSearch_MatchTemplate)
    ->Args({1, 48})->Args({1, 32})->Args({0, 48})
    ->ArgNames({"half_res", "search_px"})
    ->Unit(benchmark::kMicrosecond);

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
