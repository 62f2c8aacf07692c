// Object detection per frame pair and re-initialization at 640x480 (issue 5 targets: detection
// <= 1 ms, re-initialization <= 30 ms), on the synthetic station of the set-up tests. Baseline in
// the same run: re-initialization without the coarse alignment (plain LK registration).

#include <benchmark/benchmark.h>

#include "bench/one_core_main.h"

#include "engine/tracking/object_detector.h"
#include "engine/tracking/reinitialization_controller.h"
#include "engine/tracking/setup_controller.h"
#include "engine/tracking/start_noise_estimate.h"
#include "tests/engine/tracking/setup_scene.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace {

struct State {
  pm::test::SetupScene scene;
  pm::InitializationData init;
  pm::test::SetupFrame arriving, rotated;
  cv::Mat bg_left, bg_right;
  State() {
    bg_left = scene.background(0);
    bg_right = scene.background(1);
    const auto f = scene.render(pm::test::SetupScene::initPose());
    std::vector<pm::Vec2> clicks = f.mf_left;
    for (auto& c : clicks) c += pm::Vec2(1.5, -1.0);
    auto r = pm::runSetup({"door", f.left, f.right, bg_left, bg_right, clicks}, scene.rig());
    if (!r.ok()) std::abort();
    init = r->data;
    arriving = scene.render(pm::test::SetupScene::arrivalPose(0.0, 0.0, -0.05));
    rotated = scene.render(pm::test::SetupScene::arrivalPose(30.0, -0.45, 0.03));
  }
};
State& state() {
  static State s;
  return s;
}

void BM_DetectionFramePair_NotYetDetected(benchmark::State& st) {
  auto& s = state();
  auto det = pm::ObjectDetector::create(s.init);
  for (auto _ : st) benchmark::DoNotOptimize(det->process(s.arriving.left, s.arriving.right));
}
BENCHMARK(BM_DetectionFramePair_NotYetDetected)->Unit(benchmark::kMicrosecond);

void BM_DetectionFramePair_BothCameras(benchmark::State& st) {
  auto& s = state();
  auto det = pm::ObjectDetector::create(s.init);
  const auto f = s.scene.render(pm::test::SetupScene::initPose());
  for (auto _ : st) benchmark::DoNotOptimize(det->process(f.left, f.right));
}
BENCHMARK(BM_DetectionFramePair_BothCameras)->Unit(benchmark::kMicrosecond);

// What a track run spends on its start noise (start_noise_estimate.h, once when tracking starts):
// 0: the offset the set-up stored; 1: measured in the run (a folder written before the set-up
// stored it; what every run cost before), one re-initialization on the init frames.
void BM_StartNoiseFromSetup(benchmark::State& st) {
  auto& s = state();
  pm::InitializationData init = s.init;
  if (st.range(0) == 0) init.setup_reinit_offset = pm::measureSetupReinitOffset(init, s.scene.rig(), {});
  for (auto _ : st) {
    pm::FineSupervisionOptions fine;
    benchmark::DoNotOptimize(pm::applyStartNoiseFromSetup(init, s.scene.rig(), {}, fine));
  }
}
BENCHMARK(BM_StartNoiseFromSetup)->Arg(0)->Arg(1)->ArgName("measured_in_run")->Unit(benchmark::kMillisecond);

void BM_Reinitialization(benchmark::State& st) {
  auto& s = state();
  // 0: plain LK registration (thesis); 1: whole-region search, ECC, per-view gate (the previous
  // default); 2: the default (per-MF vote search, ECC, rigid consensus of both views);
  // 3: the default without the ECC stages; 4: the default with the whole-region search instead of
  // the per-MF vote; 5: the default with the exhaustive vote (every offset of every candidate);
  // 6: the default with the round-hole centre fit (hole_centre_refinement.h) on in refineMfs;
  // 7: the default without the stereo-consistent corners (StereoCornerOptions; the previous default);
  // 8: the default with the set-up's two edge-fit passes in the stereo corners.
  pm::ReinitializationOptions o;
  o.coarse_alignment = st.range(0) != 0;
  o.vote_search = o.rigid_consensus = st.range(0) >= 2;
  if (st.range(0) == 3) o.ecc_refinement = false;
  if (st.range(0) == 4) o.vote_search = false;
  if (st.range(0) == 5) o.vote_coarse_stride = 1;
  if (st.range(0) == 6) o.refinement.hole_centre.enabled = true;
  if (st.range(0) == 7) o.stereo_corner.enabled = false;
  if (st.range(0) == 8) o.stereo_corner.edges.iterations = 2;
  for (auto _ : st) benchmark::DoNotOptimize(pm::reinitialize(s.init, s.scene.rig(), s.rotated.left, s.rotated.right, o));
}
BENCHMARK(BM_Reinitialization)->Arg(2)->Arg(7)->Arg(8)->Arg(6)->Arg(5)->Arg(3)->Arg(4)->Arg(1)->Arg(0)->ArgName("variant")->Unit(benchmark::kMillisecond);

// Re-initialization under blurred optics (door-clean blur.sigma 2, seed 3, at its detection frame;
// the render of test_reinit_blur_sim): 0: the corner model off, as before the set-up's blur measure
// switched it on (ReinitializationOptions::corner_model_when_blurred); 1: the default.
void BM_ReinitializationBlur2(benchmark::State& st) {
  static const std::string dir = pm::test::renderSim("pm_reinit_blur", "door-clean-blur2-t10", "door-clean",
                                                     "--start 10 --set blur.sigma=2", 1, 3);
  static const auto ds = pm::openDataset(dir);
  static const auto init = ds ? pm::test::setupFromDataset(*ds) : pm::Expected<pm::InitializationData>(pm::makeError("no render"));
  if (!ds || !init) {
    st.SkipWithError("no blurred render or set-up");
    return;
  }
  static const auto l = ds->loadFrame(0, pm::View::Left), r = ds->loadFrame(0, pm::View::Right);
  if (!l || !r) {
    st.SkipWithError("frame 0 missing");
    return;
  }
  pm::ReinitializationOptions o;
  o.corner_model_when_blurred = st.range(0) != 0;
  for (auto _ : st) benchmark::DoNotOptimize(pm::reinitialize(*init, ds->sspme, *l, *r, o));
}
BENCHMARK(BM_ReinitializationBlur2)->Arg(0)->Arg(1)->ArgName("corner_model_when_blurred")->Unit(benchmark::kMillisecond);

void BM_Setup(benchmark::State& st) {
  auto& s = state();
  const auto f = s.scene.render(pm::test::SetupScene::initPose());
  const pm::SetupInput in{"door", f.left, f.right, s.bg_left, s.bg_right, s.init.mf_left};
  // variant 0: without the silhouette edge runs (silhouette_edge_run.h); 1: the default; 2: the
  // default without the stereo-consistent corners (StereoCornerOptions; the previous default).
  pm::SetupOptions o;
  o.silhouette_run.enabled = st.range(0) != 0;
  if (st.range(0) == 2) o.stereo_corner.enabled = false;
  for (auto _ : st) benchmark::DoNotOptimize(pm::runSetup(in, s.scene.rig(), o));
}
BENCHMARK(BM_Setup)->Arg(0)->Arg(1)->Arg(2)->ArgName("variant")->Unit(benchmark::kMillisecond);

// Set-up of the simulator's fender (one frame of fender-people rendered by build/bin/panelmark,
// run from the repository root): 0 without, 1 with the silhouette edge runs
// (silhouette_edge_run.h), which are tried for every non-hole MF that the disk fit leaves
// unrefined or refined to a click's precision.
void BM_SetupFender(benchmark::State& st) {
  static const std::string dir = pm::test::renderSim("bench_setup", "fender", "fender-people", "", 1);
  auto ds = pm::openDataset(dir);
  if (dir.empty() || !ds) {
    st.SkipWithError("cannot render fender-people (run from the repository root after building panelmark)");
    return;
  }
  pm::SetupOptions o;
  o.silhouette_run.enabled = st.range(0) != 0;
  for (auto _ : st) benchmark::DoNotOptimize(pm::test::setupReportFromDataset(*ds, o));
}
BENCHMARK(BM_SetupFender)->Arg(0)->Arg(1)->ArgName("edge_run")->Unit(benchmark::kMillisecond);

// Re-initialization of the fender arriving turned 25 deg (door-rotated's path, seed 12, frame 10:
// its detection frame; the render of test_turned_fender_sim): 0 every MF refined as a corner,
// 1 the default, each MF refined as the set-up did (ReinitializationOptions::refine_by_setup_kind:
// 3 hole centre fits, 14 silhouette vertex fits seeded by the set-up's edges).
void BM_ReinitializationFender(benchmark::State& st) {
  static const std::string dir = pm::test::renderSim("pm_turned_fender", "fender_rotated_s12", "door-rotated",
                                                     "--seed 12 --set panel.type=fender", 11);
  static const auto ds = pm::openDataset(dir);
  static const auto init = ds ? pm::test::setupFromDataset(*ds) : pm::Expected<pm::InitializationData>(pm::makeError("no dataset"));
  if (dir.empty() || !ds || !init) {
    st.SkipWithError("cannot render or set up the turned fender (run from the repository root after building panelmark)");
    return;
  }
  const auto l = ds->loadFrame(10, pm::View::Left), r = ds->loadFrame(10, pm::View::Right);
  if (!l || !r) {
    st.SkipWithError("turned fender: frame 10 missing");
    return;
  }
  pm::ReinitializationOptions o;
  o.refine_by_setup_kind = st.range(0) != 0;
  for (auto _ : st) benchmark::DoNotOptimize(pm::reinitialize(*init, ds->sspme, *l, *r, o));
}
BENCHMARK(BM_ReinitializationFender)->Arg(0)->Arg(1)->ArgName("by_kind")->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return pm::bench::runOnOneCore(argc, argv); }
