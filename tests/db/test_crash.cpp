// Crash safety and concurrency, with real processes: a writer killed by SIGKILL at random
// moments, and readers listing runs while a writer appends frames.

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "db/store.h"
#include "tests/db/db_test_util.h"

using namespace pm::db;
using pm::db::test::ChildProcess;
using pm::db::test::ScratchDir;

namespace {

std::string writerExe() { return pm::db::test::binDir() + "/db_test_writer"; }

int64_t makeRun(const std::string& dir) {
  auto s = Store::open(dir);
  EXPECT_TRUE(s.ok());
  auto pt = s->upsertPanelType({.name = "door", .init_folder = "init/door", .mf_count = 10});
  auto run = s->beginRun({.panel_type_id = *pt, .source_dataset = "crash-test"});
  EXPECT_TRUE(run.ok());
  return *run;
}

}  // namespace

// 24 writer processes in a row, each killed with SIGKILL at a random moment: every 4th one
// 0-20 ms after it started (while it opens the store), the others 0-60 ms after their first
// commit (mid-transaction, mid-checkpoint, between commit and report). After each
// kill a fresh connection must find an intact file holding every frame the child reported
// committed (it reports only after COMMIT returned), each with exactly the values written.
TEST(StoreCrashSafety, SigkilledWriterNeverLosesCommittedFramesOrCorruptsTheFile) {
  ScratchDir d;
  const int64_t run = makeRun(d.path());
  std::mt19937 rng(20261212);
  std::uniform_int_distribution<int> startup_delay_us(0, 20000), running_delay_us(0, 60000);
  constexpr int kKills = 24;
  int64_t next = 0;
  size_t total_reported = 0;
  int kills_with_commits = 0;
  for (int k = 0; k < kKills; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    // Odd kills: frames as fast as possible (large transactions); even: paced at 5 kHz, so
    // commits of a few frames follow each other and kills land between and inside them.
    auto child = ChildProcess::spawn({writerExe(), "record", "--store", d.path(), "--run", std::to_string(run),
                                      "--start", std::to_string(next), "--batch", "8", "--interval-ms", "2",
                                      "--pace-us", k % 2 ? "0" : "200"});
    ASSERT_GT(child.pid, 0);
    std::string out;
    if (k % 4 == 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(startup_delay_us(rng)));
    } else {
      out = child.readFirstLine();
      std::this_thread::sleep_for(std::chrono::microseconds(running_delay_us(rng)));
    }
    ::kill(child.pid, SIGKILL);
    out += child.readAll();
    const int status = child.wait();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child ended by itself: " << out;
    ASSERT_EQ(out.find("ERROR"), std::string::npos) << out;

    std::set<int64_t> reported;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty() && lines.good()) reported.insert(std::stoll(line));  // a cut last line is skipped
    total_reported += reported.size();
    if (!reported.empty()) ++kills_with_commits;

    {
      // What 'panelmark db list' does right after a crash: a read-only connection first.
      auto ro = Store::open(d.path(), OpenMode::ReadOnly);
      ASSERT_TRUE(ro.ok()) << ro.message();
      auto n = ro->frameCount(run);
      ASSERT_TRUE(n.ok()) << n.message();
      ASSERT_GE(*n, static_cast<int64_t>(reported.size()));
    }
    auto s = Store::open(d.path(), OpenMode::ReadWrite);  // recovers the WAL like any reopen
    ASSERT_TRUE(s.ok()) << s.message();
    auto ic = s->database().prepare("PRAGMA integrity_check");
    ASSERT_TRUE(ic.ok());
    ASSERT_TRUE(*ic->step());
    ASSERT_EQ(ic->columnText(0), "ok");
    auto frames = s->frames(run);
    ASSERT_TRUE(frames.ok()) << frames.message();
    std::set<int64_t> stored;
    for (const auto& f : *frames) {
      stored.insert(f.index);
      ASSERT_TRUE(pm::db::test::sameFrame(f, pm::db::test::syntheticFrame(run, f.index))) << "frame " << f.index;
    }
    for (int64_t i : reported) ASSERT_TRUE(stored.count(i)) << "committed frame " << i << " lost";
    // Transactions are all-or-nothing and the child writes in index order: no holes.
    ASSERT_EQ(static_cast<int64_t>(stored.size()), stored.empty() ? 0 : *stored.rbegin() + 1);
    EXPECT_EQ(*s->database().queryInt("SELECT frame_count FROM runs WHERE id = " + std::to_string(run)),
              static_cast<int64_t>(stored.size()));
    EXPECT_EQ(*s->database().queryInt("SELECT count(*) FROM events WHERE run_id = " + std::to_string(run)),
              static_cast<int64_t>(stored.size()));  // one event per frame, same transaction
    next = static_cast<int64_t>(stored.size());
  }
  // Not a vacuous pass: the children killed while running had committed frames.
  EXPECT_GE(kills_with_commits, kKills * 3 / 4);
  EXPECT_GT(total_reported, static_cast<size_t>(kKills));
  RecordProperty("kills", kKills);
  RecordProperty("frames_committed", static_cast<int>(next));
  std::printf("crash test: %d SIGKILLs, %d with commits, %lld frames on disk\n", kKills, kills_with_commits,
              static_cast<long long>(next));
}

// Two reader processes (one read-only, one read-write, each reopening the store as the CLI
// would) list runs for 1.5 s while a writer commits every frame on its own (one every ~0.4 ms);
// the read-write one also updates a panel type each time, so two writers contend for the lock.
TEST(StoreConcurrency, ReadersListRunsWhileAWriterAppendsWithoutLockErrors) {
  ScratchDir d;
  const int64_t run = makeRun(d.path());
  auto writer = ChildProcess::spawn({writerExe(), "record", "--store", d.path(), "--run", std::to_string(run),
                                     "--start", "0", "--count", "3000", "--batch", "1", "--interval-ms", "1",
                                     "--pace-us", "400"});
  auto ro = ChildProcess::spawn({writerExe(), "list", "--store", d.path(), "--ms", "1500", "--readonly"});
  auto rw = ChildProcess::spawn({writerExe(), "list", "--store", d.path(), "--ms", "1500", "--write"});
  const std::string ro_out = ro.readAll(), rw_out = rw.readAll();
  const int ro_status = ro.wait(), rw_status = rw.wait();
  const std::string w_out = writer.readAll();
  const int w_status = writer.wait();
  EXPECT_TRUE(WIFEXITED(ro_status) && WEXITSTATUS(ro_status) == 0) << ro_out;
  EXPECT_TRUE(WIFEXITED(rw_status) && WEXITSTATUS(rw_status) == 0) << rw_out;
  EXPECT_TRUE(WIFEXITED(w_status) && WEXITSTATUS(w_status) == 0) << w_out.substr(w_out.size() > 300 ? w_out.size() - 300 : 0);
  EXPECT_EQ(ro_out.find("locked"), std::string::npos);
  EXPECT_EQ(rw_out.find("locked"), std::string::npos);
  // The readers really ran alongside the writer. The second writer gets the lock between the
  // recorder's commits through SQLite's polling busy handler (sleeps of up to 100 ms), so it
  // completes fewer rounds; what matters is that none failed.
  EXPECT_GT(std::atol(ro_out.c_str()), 10);
  EXPECT_GE(std::atol(rw_out.c_str()), 1);
  auto s = Store::open(d.path(), OpenMode::ReadOnly);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s->frameCount(run), 3000);
  auto audit = s->audit();
  ASSERT_TRUE(audit.ok());
  EXPECT_GE(static_cast<long>(audit->size()), std::atol(rw_out.c_str()));  // every config write landed
  std::printf("concurrency: %ld read-only and %ld read-write listings during the writes\n",
              std::atol(ro_out.c_str()), std::atol(rw_out.c_str()));
}
