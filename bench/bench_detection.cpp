// Object detection per frame pair at 640x480 (issue 5 target: <= 1 ms), on the synthetic station
// of the set-up tests, panel 5 cm before its init pose (not yet detected). Baseline in the same
// run: the thesis' signatures alone (ObjectDetector::process) vs. the sequence detector with the
// arrival rule (ArrivalDetector: signatures + per-MF ZNCC offset in both views).

#include <benchmark/benchmark.h>

#include "engine/tracking/object_detector.h"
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
  pm::ArrivalDetector det(std::move(*created));
  for (auto _ : st) benchmark::DoNotOptimize(det.process(s.arriving.left, s.arriving.right));
}
BENCHMARK(BM_Detection_WithArrivalRule)->Arg(32)->Arg(16)->ArgName("search_px")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
