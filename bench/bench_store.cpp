// Station store speed on a real file (a folder under /tmp, synchronous=FULL, WAL).
//   Frames of a 10-MF run appended per second: through the RunRecorder (what a live run uses),
//   through Store::appendFrames in one transaction, and the baseline in the same run: raw
//   sqlite3 INSERTs of the same rows in one transaction on the same table. A commit per frame
//   shows what the batching saves. RecorderAddLatency is the time the tracker's thread spends
//   in add(), i.e. what a 30 Hz loop waits for.
//   Listing 10,000 runs with their summaries.
// Run: build/bin/bench_store --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "db/run_recorder.h"
#include "db/store.h"

namespace {

using namespace pm::db;

constexpr int kFramesPerRun = 3000;  // 100 s at 30 Hz
constexpr int kMf = 10;

FrameRecord frame(int64_t run, int64_t i) {
  FrameRecord f;
  f.run_id = run;
  f.index = i;
  f.t = i / 30.0;
  f.state = "tracking";
  for (int k = 0; k < kMf; ++k) {
    f.mf_left.insert(f.mf_left.end(), {100.0 + k + 0.01 * i, 200.0 + k});
    f.mf_right.insert(f.mf_right.end(), {90.0 + k + 0.01 * i, 201.0 + k});
    f.mf_3d.insert(f.mf_3d.end(), {0.01 * k, 0.02, 3.1 + 0.001 * i});
  }
  return f;
}

struct BenchStore {
  std::string dir;
  int64_t panel_type = 0;
  explicit BenchStore(const std::string& tag) {
    std::string t = "/tmp/pm-bench-" + tag + "-XXXXXX";
    dir = ::mkdtemp(t.data());
    auto s = Store::open(dir);
    panel_type = *s->upsertPanelType({.name = "door", .init_folder = "init/door", .mf_count = kMf});
  }
  ~BenchStore() { std::filesystem::remove_all(dir); }
  int64_t newRun() {
    auto s = Store::open(dir);
    return *s->beginRun({.panel_type_id = panel_type});
  }
};

std::vector<FrameRecord> runFrames(int64_t run) {
  std::vector<FrameRecord> v;
  for (int i = 0; i < kFramesPerRun; ++i) v.push_back(frame(run, i));
  return v;
}

void BM_Baseline_RawInsertOneTransaction(benchmark::State& st) {
  BenchStore b("raw");
  auto store = Store::open(b.dir);
  sqlite3* db = store->database().handle();
  sqlite3_stmt* ins = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO frames(run_id, frame_index, t, state, mf_left, mf_right, mf_3d, motion, pose) "
                     "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)", -1, &ins, nullptr);
  for (auto _ : st) {
    st.PauseTiming();
    const int64_t run = b.newRun();
    const auto frames = runFrames(run);
    st.ResumeTiming();
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (const auto& f : frames) {
      sqlite3_bind_int64(ins, 1, f.run_id);
      sqlite3_bind_int64(ins, 2, f.index);
      sqlite3_bind_double(ins, 3, f.t);
      sqlite3_bind_text(ins, 4, f.state.c_str(), -1, SQLITE_STATIC);
      sqlite3_bind_blob(ins, 5, f.mf_left.data(), int(f.mf_left.size() * 8), SQLITE_STATIC);
      sqlite3_bind_blob(ins, 6, f.mf_right.data(), int(f.mf_right.size() * 8), SQLITE_STATIC);
      sqlite3_bind_blob(ins, 7, f.mf_3d.data(), int(f.mf_3d.size() * 8), SQLITE_STATIC);
      sqlite3_bind_blob(ins, 8, f.motion.data(), 96, SQLITE_STATIC);
      sqlite3_bind_blob(ins, 9, f.pose.data(), 96, SQLITE_STATIC);
      if (sqlite3_step(ins) != SQLITE_DONE) st.SkipWithError(sqlite3_errmsg(db));
      sqlite3_reset(ins);
    }
    sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  }
  sqlite3_finalize(ins);
  st.SetItemsProcessed(st.iterations() * kFramesPerRun);
}
BENCHMARK(BM_Baseline_RawInsertOneTransaction)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StoreAppendFramesOneTransaction(benchmark::State& st) {
  BenchStore b("append");
  auto store = Store::open(b.dir);
  for (auto _ : st) {
    st.PauseTiming();
    const int64_t run = b.newRun();
    const auto frames = runFrames(run);
    st.ResumeTiming();
    if (auto s = store->appendFrames(frames); !s) st.SkipWithError(s.message().c_str());
  }
  st.SetItemsProcessed(st.iterations() * kFramesPerRun);
}
BENCHMARK(BM_StoreAppendFramesOneTransaction)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole run through the recorder: open, add every frame, close (= everything committed).
void BM_RecorderAppend10Mf(benchmark::State& st) {
  BenchStore b("recorder");
  for (auto _ : st) {
    st.PauseTiming();
    const int64_t run = b.newRun();
    auto frames = runFrames(run);
    st.ResumeTiming();
    auto rec = RunRecorder::open(b.dir, run);
    for (auto& f : frames)
      if (auto s = (*rec)->add(std::move(f)); !s)  // same rows as the baseline: frames only
        st.SkipWithError(s.message().c_str());
    if (auto s = (*rec)->close(); !s) st.SkipWithError(s.message().c_str());
  }
  st.SetItemsProcessed(st.iterations() * kFramesPerRun);
}
BENCHMARK(BM_RecorderAppend10Mf)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the tracking thread pays per frame: add() alone, frames paced at 30 Hz x 100 (so that
// commits happen while adding) -- only the add() calls are timed.
void BM_RecorderAddLatency(benchmark::State& st) {
  BenchStore b("latency");
  const int64_t run = b.newRun();
  auto rec = RunRecorder::open(b.dir, run);
  int64_t i = 0;
  double worst = 0;
  for (auto _ : st) {
    FrameRecord f = frame(run, i++);
    const auto t0 = std::chrono::steady_clock::now();
    if (auto s = (*rec)->add(std::move(f)); !s) st.SkipWithError(s.message().c_str());
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(dt);
    worst = std::max(worst, dt);
    st.PauseTiming();
    ::usleep(333);  // 3 kHz: many commits happen during the measurement
    st.ResumeTiming();
  }
  if (auto s = (*rec)->close(); !s) st.SkipWithError(s.message().c_str());
  st.counters["worst_us"] = worst * 1e6;
}
BENCHMARK(BM_RecorderAddLatency)->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(3000);

// No batching: one transaction (and one fsync) per frame, for 300 frames.
void BM_CommitPerFrame(benchmark::State& st) {
  BenchStore b("perframe");
  auto store = Store::open(b.dir);
  for (auto _ : st) {
    st.PauseTiming();
    const int64_t run = b.newRun();
    const auto frames = runFrames(run);
    st.ResumeTiming();
    for (int i = 0; i < 300; ++i)
      if (auto s = store->appendFrames({frames[i]}); !s) st.SkipWithError(s.message().c_str());
  }
  st.SetItemsProcessed(st.iterations() * 300);
}
BENCHMARK(BM_CommitPerFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// 10,000 runs with summaries; each iteration lists them all (what 'panelmark db list' does).
void BM_ListRuns10000(benchmark::State& st) {
  BenchStore b("list");
  {
    auto s = Store::open(b.dir);
    auto cal = *s->addCalibration({.kind = kCalibStereo, .file = "rig.yaml", .active = true});
    auto tx = Transaction::begin(s->database());
    for (int i = 0; i < 10000; ++i) {
      auto run = s->beginRun({.panel_type_id = b.panel_type, .calibration_ids = {cal}, .source_dataset = "sim/ds"});
      (void)s->finishRun(*run, kRunCompleted,
                         R"({"frames":3000,"rmse_mm":)" + std::to_string(0.5 + 1e-4 * i) + R"(,"marks":4,"lost":0})");
    }
    (void)tx->commit();
  }
  auto s = Store::open(b.dir, OpenMode::ReadOnly);
  size_t n = 0;
  for (auto _ : st) {
    auto runs = s->listRuns();
    if (!runs) st.SkipWithError(runs.message().c_str());
    n = runs->size();
    benchmark::DoNotOptimize(runs->data());
  }
  if (n != 10000) st.SkipWithError("expected 10,000 runs");
  st.SetItemsProcessed(st.iterations() * 10000);
}
BENCHMARK(BM_ListRuns10000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
