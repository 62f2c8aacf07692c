// Helper process of the store tests (not installed). Modes:
//   record --store DIR --run ID --start N [--count C] [--batch B] [--interval-ms T] [--pace-us P]
//          [--fsize-limit BYTES]
//       appends synthetic frames N, N+1, ... through a RunRecorder; after each commit writes the
//       committed indices to stdout, one per line (so a parent that kills it knows what is on
//       disk). On a write error prints "ERROR <message>" and exits 3. --fsize-limit sets
//       RLIMIT_FSIZE (SIGXFSZ ignored) so that writes fail with EFBIG as on a full disk.
//   list --store DIR --ms T [--readonly] [--write]
//       opens the store and lists runs (with frame counts) in a loop for T ms; with --write it
//       also changes the configuration each time (a second writer, like the GUI during a run).
//       Any error is printed as "ERROR <message>" and exits 3; else prints the number of listings.

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "db/run_recorder.h"
#include "db/store.h"
#include "tests/db/db_test_util.h"

using namespace pm::db;

namespace {

void writeAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w <= 0) return;
    done += static_cast<size_t>(w);
  }
}

int record(std::map<std::string, std::string>& a) {
  if (a.count("fsize-limit")) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit r{};
    r.rlim_cur = r.rlim_max = std::strtoull(a["fsize-limit"].c_str(), nullptr, 10);
    if (setrlimit(RLIMIT_FSIZE, &r) != 0) return 4;
  }
  RecorderOptions o;
  o.batch_frames = a.count("batch") ? std::strtoul(a["batch"].c_str(), nullptr, 10) : 16;
  o.flush_interval_ms = a.count("interval-ms") ? std::atoi(a["interval-ms"].c_str()) : 10;
  o.on_commit = [](const std::vector<int64_t>& idx) {
    std::string s;
    for (int64_t i : idx) s += std::to_string(i) + "\n";
    writeAll(1, s);
  };
  const int64_t run = std::atoll(a["run"].c_str());
  auto rec = RunRecorder::open(a["store"], run, o);
  if (!rec) {
    writeAll(1, "ERROR " + rec.message() + "\n");
    return 3;
  }
  const int64_t start = std::atoll(a["start"].c_str());
  const int64_t count = a.count("count") ? std::atoll(a["count"].c_str()) : (int64_t(1) << 40);
  const int pace_us = a.count("pace-us") ? std::atoi(a["pace-us"].c_str()) : 0;
  for (int64_t i = start; i < start + count; ++i) {
    if (pace_us > 0) ::usleep(static_cast<useconds_t>(pace_us));
    pm::db::EventRecord e{.kind = "coarse_correction", .view = "L", .mf = i % 10, .detail = "{}"};
    if (auto s = (*rec)->add(pm::db::test::syntheticFrame(run, i), {e}); !s) {
      writeAll(1, "ERROR " + s.message() + "\n");
      return 3;
    }
  }
  if (auto s = (*rec)->close(); !s) {
    writeAll(1, "ERROR " + s.message() + "\n");
    return 3;
  }
  return 0;
}

int list(std::map<std::string, std::string>& a) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::atoi(a["ms"].c_str()));
  long listings = 0;
  const OpenMode mode = a.count("readonly") ? OpenMode::ReadOnly : OpenMode::ReadWrite;
  while (std::chrono::steady_clock::now() < until) {
    auto store = Store::open(a["store"], mode);  // a new connection each time, as a CLI would
    if (!store) {
      writeAll(1, "ERROR " + store.message() + "\n");
      return 3;
    }
    for (int k = 0; k < 5; ++k) {
      auto runs = store->listRuns();
      if (!runs) {
        writeAll(1, "ERROR " + runs.message() + "\n");
        return 3;
      }
      for (const auto& r : *runs)
        if (auto n = store->frameCount(r.id); !n) {
          writeAll(1, "ERROR " + n.message() + "\n");
          return 3;
        }
      if (a.count("write"))
        if (auto w = store->upsertPanelType({.name = "door", .init_folder = "init/door", .mf_count = 10,
                                             .options_json = "{\"listing\":" + std::to_string(listings) + "}"});
            !w) {
          writeAll(1, "ERROR " + w.message() + "\n");
          return 3;
        }
      ++listings;
    }
  }
  writeAll(1, std::to_string(listings) + "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::map<std::string, std::string> a;
  for (int i = 2; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) return 2;
    k = k.substr(2);
    if (k == "readonly" || k == "write") a[k] = std::string(1, '1');  // GCC 12 -Wrestrict false positive on = "1"
    else if (i + 1 < argc) a[k] = argv[++i];
    else return 2;
  }
  const std::string mode = argv[1];
  if (mode == "record") return record(a);
  if (mode == "list") return list(a);
  return 2;
}
