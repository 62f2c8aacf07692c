// One tracked stereo frame (LK pyramids of both views + supervision + Sampson + triangulation +
// motion) on pre-rendered synthetic sequences (tests/engine/tracking/synthetic_scene.h).
// Each repetition is ONE frame (Iterations(1)), so median and p99 are per-frame figures.
// Baseline in the same run: plain LK (--no-supervision), and the pyramid build alone.
// The repetition count of the per-frame benchmarks is fixed below so the figures need no flags.
// Single-threaded (see main): "Time" is wall time, "CPU" this thread's CPU time; on the shared
// machine the CPU column is the cost, the wall column adds the waits for a core.

#include <algorithm>
#include <map>
#include <tuple>
#include <ctime>
#include <memory>
#include <optional>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/one_core_main.h"
#include <opencv2/core.hpp>

#include "engine/tracking/tracking_controller.h"
#include "tests/engine/tracking/synthetic_scene.h"

namespace {

using pm::test::SceneFrame;
using pm::test::SyntheticScene;

constexpr int kFrames = 24;
// Capture interval passed with every frame, as the track pipeline does (0.5 Hz, the scenarios'
// default): with it the fine fit carries the motion prior (motion_prior.h), so its cost is counted.
constexpr double kFramePeriodS = 2.0;

struct Sequence {
  std::unique_ptr<SyntheticScene> scene;
  std::vector<SceneFrame> frames;
};

// n MFs: the scene's 10 corners, repeated with sub-millimetre offsets beyond 10 (same cost per MF).
// `occluded`: the synthetic occluder crosses the MFs (hiding some in one view before the other).
const Sequence& sequence(double scale, int n, bool occluded = false) {
  static std::map<std::tuple<int, int, bool>, Sequence> cache;
  auto key = std::make_tuple(int(scale * 1000), n, occluded);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Sequence s;
  s.scene = std::make_unique<SyntheticScene>(11, scale);
  std::vector<pm::Vec3> base;
  for (int i = 0; i < 10; ++i) {
    // The constructor's MFs (texture corners in metres on the panel).
    const int c[][2] = {{250, 150}, {650, 150}, {650, 380}, {250, 380}, {720, 430},
                        {860, 430}, {860, 480}, {720, 480}, {120, 470}, {380, 520}};
    base.emplace_back(c[i][0] * 1e-3 - 0.5, c[i][1] * 1e-3 - 0.3, 0.0);
  }
  std::vector<pm::Vec3> mfs;
  for (int i = 0; i < n; ++i) mfs.push_back(base[size_t(i % 10)] + pm::Vec3(0.3e-3 * (i / 10), 0, 0));
  s.scene->setMfModel(mfs);
  pm::test::Occluder occ;
  occ.enabled = occluded;
  occ.speed_px = 30.0;  // crosses the 640 px frame within the sequence
  for (int k = 0; k < kFrames; ++k) s.frames.push_back(s.scene->render(SyntheticScene::poseAt(k), k, occ));
  return cache.emplace(key, std::move(s)).first->second;
}

struct Runner {
  std::optional<pm::TrackingController> ctl;
  int next = 0;
};

void trackOneFrame(benchmark::State& st, double scale, int n, bool supervision, bool brightness_check = true) {
  const Sequence& seq = sequence(scale, n);
  static std::map<std::tuple<int, int, bool, bool>, Runner> runners;
  Runner& r = runners[{int(scale * 1000), n, supervision, brightness_check}];
  pm::TrackingOptions o;
  o.supervision = supervision;
  o.lk.brightness_change = brightness_check;
  if (!r.ctl || r.next >= kFrames) {
    const SceneFrame& f0 = seq.frames[0];
    auto c = pm::TrackingController::create(seq.scene->rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right}, o);
    if (!c) {
      st.SkipWithError(c.message().c_str());
      return;
    }
    r.ctl.emplace(std::move(*c));
    r.next = 1;
  }
  const SceneFrame& f = seq.frames[size_t(r.next++)];
  for (auto _ : st) {
    auto out = r.ctl->track(f.left, f.right, 1.0, kFramePeriodS);
    benchmark::DoNotOptimize(out);
  }
}

double p99(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, size_t(0.99 * double(s.size())))];
}

void BM_TrackFrame_Supervised(benchmark::State& st) { trackOneFrame(st, 1.0, int(st.range(0)), true); }
void BM_TrackFrame_PlainLk(benchmark::State& st) { trackOneFrame(st, 1.0, int(st.range(0)), false); }
// The same without LK's brightness-change check (lk_brightness_change.h): its cost.
void BM_TrackFrame_Supervised_NoBrightnessCheck(benchmark::State& st) {
  trackOneFrame(st, 1.0, int(st.range(0)), true, false);
}
void BM_TrackFrame_Supervised_1392x1040(benchmark::State& st) {
  trackOneFrame(st, 2.175, int(st.range(0)), true);
}

// The whole-image part: two pyramids with derivatives (what every frame must pay).
void BM_PyramidPair_640x480(benchmark::State& st) {
  const Sequence& seq = sequence(1.0, 10);
  pm::TrackingLkOptions o;
  for (auto _ : st) {
    auto a = pm::buildFramePyramid(seq.frames[1].left, o);
    auto b = pm::buildFramePyramid(seq.frames[1].right, o);
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
  }
}

// Thread CPU time, ms: the 2 cores are shared, wall time is inflated by other processes.
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

// Supervised over plain LK (--no-supervision) in the same run: two controllers from the same
// start on the same sequence, frame k tracked by one then the other (interleaved, so a change of
// the machine's load hits both), thread CPU time per frame (the 2 cores are shared; wall time
// counts other processes). One iteration = the 23 tracked frames; counters over all iterations:
// per-frame medians of each mode, their ratio (the figure), and the ratio of the totals.
// --benchmark_repetitions=N reports the spread of these over N runs.
void BM_SupervisionRatio_640x480(benchmark::State& st) {
  const Sequence& seq = sequence(1.0, int(st.range(0)));
  const SceneFrame& f0 = seq.frames[0];
  std::vector<double> sup, plain;
  for (auto _ : st) {
    std::optional<pm::TrackingController> c[2];
    for (int mode = 0; mode < 2; ++mode) {
      pm::TrackingOptions o;
      o.supervision = mode == 0;
      auto made = pm::TrackingController::create(seq.scene->rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right}, o);
      if (!made) {
        st.SkipWithError(made.message().c_str());
        return;
      }
      c[mode].emplace(std::move(*made));
    }
    for (int k = 1; k < kFrames; ++k)
      for (int mode = 0; mode < 2; ++mode) {
        const SceneFrame& f = seq.frames[size_t(k)];
        const double t0 = cpuMs();
        benchmark::DoNotOptimize(c[mode]->track(f.left, f.right, 1.0, kFramePeriodS));
        (mode == 0 ? sup : plain).push_back(cpuMs() - t0);
      }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  auto sum = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s;
  };
  const double ms = median(sup), mp = median(plain);
  st.counters["supervised_cpu_ms_median"] = ms;
  st.counters["plain_cpu_ms_median"] = mp;
  st.counters["ratio_of_medians"] = ms / mp;
  st.counters["ratio_of_totals"] = sum(sup) / sum(plain);
}

// Supervised with an option on over the same with it off, interleaved in the same run, thread CPU
// time per frame: the option's cost.
template <class Toggle>
void optionRatio(benchmark::State& st, Toggle toggle, const char* on_name, const char* off_name,
                 bool occluded = false) {
  const Sequence& seq = sequence(1.0, int(st.range(0)), occluded);
  double on = 0, off = 0;
  for (auto _ : st) {
    for (int mode = 0; mode < 2; ++mode) {
      pm::TrackingOptions o;
      toggle(o, mode == 0);
      const SceneFrame& f0 = seq.frames[0];
      auto c = pm::TrackingController::create(seq.scene->rig(), {f0.left, f0.right, f0.mf_left, f0.mf_right}, o);
      const double t0 = cpuMs();
      for (int k = 1; k < kFrames; ++k) benchmark::DoNotOptimize(
          c->track(seq.frames[size_t(k)].left, seq.frames[size_t(k)].right, 1.0, kFramePeriodS));
      (mode == 0 ? on : off) += cpuMs() - t0;
    }
  }
  st.counters[on_name] = on / double(st.iterations()) / (kFrames - 1);
  st.counters[off_name] = off / double(st.iterations()) / (kFrames - 1);
  st.counters["ratio"] = on / off;
}

// The brightness-change check (lk_brightness_change.h).
void BM_BrightnessCheckRatio_640x480(benchmark::State& st) {
  optionRatio(st, [](pm::TrackingOptions& o, bool on) { o.lk.brightness_change = on; }, "check_cpu_ms_per_frame",
              "no_check_cpu_ms_per_frame");
}

// The drift correction against the reference appearance (reference_registration.h).
void BM_ReferenceCorrectionRatio_640x480(benchmark::State& st) {
  optionRatio(st, [](pm::TrackingOptions& o, bool on) { o.reference.enabled = on; }, "correction_cpu_ms_per_frame",
              "no_correction_cpu_ms_per_frame");
}

// The one-view observations of the fine fit (fine.fit_one_view_mfs, reference.one_view_matches)
// on the occluded sequence, where MFs are seen in one view only.
void BM_OneViewFitRatio_640x480_Occluded(benchmark::State& st) {
  optionRatio(
      st,
      [](pm::TrackingOptions& o, bool on) {
        o.fine.fit_one_view_mfs = on;
        o.reference.one_view_matches = on;
      },
      "one_view_cpu_ms_per_frame", "both_views_only_cpu_ms_per_frame", true);
}

#define PER_FRAME(b) \
  b->Iterations(1)->Repetitions(200)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond) \
   ->ComputeStatistics("p99", [](const std::vector<double>& v) { return p99(v); })

}  // namespace

PER_FRAME(BENCHMARK(BM_TrackFrame_Supervised)->Arg(10)->Arg(20)->Arg(40));
PER_FRAME(BENCHMARK(BM_TrackFrame_PlainLk)->Arg(10)->Arg(20)->Arg(40));
PER_FRAME(BENCHMARK(BM_TrackFrame_Supervised_NoBrightnessCheck)->Arg(10)->Arg(40));
PER_FRAME(BENCHMARK(BM_TrackFrame_Supervised_1392x1040)->Arg(10));
BENCHMARK(BM_PyramidPair_640x480)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SupervisionRatio_640x480)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_BrightnessCheckRatio_640x480)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_ReferenceCorrectionRatio_640x480)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_OneViewFitRatio_640x480_Occluded)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(5);

int main(int argc, char** argv) { return pm::bench::runOnOneCore(argc, argv); }
