// Station simulator rendering speed: one SSPME view of the door at its init pose, with and
// without the people and the robot, against the cost of the post-processing alone (baseline).

#include <benchmark/benchmark.h>

#include "engine/sim/panel_model.h"
#include "engine/sim/station_layout.h"
#include "engine/sim/view_renderer.h"
#include "engine/station/default_rigs.h"

namespace {

using namespace pm;
using namespace pm::sim;

// The renderer's default options (the grid the datasets are rendered with), on `threads` threads.
RenderOptions withThreads(int threads) {
  RenderOptions o;
  o.threads = threads;
  return o;
}

struct Fixture {
  StereoRig rig = defaultSspmeRig();
  PanelModel door = makePanel("door");
  Lighting light;
  RenderOptions opt;
  ViewRenderer view;
  Fixture(int threads)
      : opt{withThreads(threads)}, view(rig.right, RigidTransform::identity(), stationBackground(1.0), light, opt) {}
  std::vector<Object> scene(bool occluders) const {
    std::vector<Object> objs = {panelObject(door, initPanelPose())};
    if (occluders) {
      auto arm = stationRobot().objectsAt(0.45);
      objs.insert(objs.end(), arm.begin(), arm.end());
      Walker w;
      auto body = walkerObjects(w, 0.0);
      objs.insert(objs.end(), body.begin(), body.end());
    }
    return objs;
  }
};

void BM_FinishImage(benchmark::State& state) {
  Fixture f(1);
  const cv::Mat r = f.view.background(1.0f);
  uint64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(finishImage(r, 0.7, 2.0, ++k));
}
BENCHMARK(BM_FinishImage)->Unit(benchmark::kMillisecond);

void BM_RenderDoorView(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(1)));
  const auto objs = f.scene(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(f.view.render(objs, f.light, {}));
}
BENCHMARK(BM_RenderDoorView)->ArgNames({"occluders", "threads"})->Args({0, 1})->Args({1, 1})->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

void BM_PanelMesh(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(makePanel("door"));
}
BENCHMARK(BM_PanelMesh)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
