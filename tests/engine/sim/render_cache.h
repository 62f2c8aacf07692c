#pragma once
// A simulator render shared by every test process of one build. gtest_discover_tests runs each
// TEST() in its own process, so a render cached per process was made again by every test that
// needs it (SimAcceptance's door-clean twice, MfCornerBias's door and fender travels up to three
// times each). Here a dataset lives in <PANELMARK_BIN>/../test-renders/<renderer>-<stamp>/<name>,
// where <renderer> names the binary that renders it (the panelmark CLI, or the test binary itself
// for in-process renders) and <stamp> is PM_RENDER_SOURCE_STAMP, a hash of the simulator's sources
// computed at build time (tests/CMakeLists.txt): a change to the simulator renders afresh and
// removes the previous stamps' folders, while a change to the estimator, the store or the GUI
// reuses them (the binary's size and modification time, the former stamp, re-rendered every test
// dataset, ~5 minutes, after any engine change). A lock file per dataset makes a second process
// wait for the first one's render instead of repeating it; the simulator moves a finished dataset
// into place in one rename, so a folder with station.json is complete.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "tests/render_source_stamp.h"

namespace pm::test {

// The folder of this build's shared renders for a renderer identified by `renderer_file`.
inline std::filesystem::path renderCacheRoot(const std::string& renderer_file) {
  namespace fs = std::filesystem;
  const char* bin = std::getenv("PANELMARK_BIN");
  const fs::path base = bin ? fs::path(bin).parent_path() / "test-renders"
                            : fs::temp_directory_path() / ("panelmark-test-renders-" + std::to_string(::getuid()));
  const std::string stamp = fs::path(renderer_file).filename().string() + "-" + PM_RENDER_SOURCE_STAMP;
  const fs::path root = base / stamp;
  std::error_code ec;
  if (!fs::exists(root, ec)) {
    fs::create_directories(base, ec);
    // Renders of previous builds of the same renderer are stale.
    for (const auto& e : fs::directory_iterator(base, ec)) {
      const std::string n = e.path().filename().string();
      if (n != stamp && n.rfind(fs::path(renderer_file).filename().string() + "-", 0) == 0) fs::remove_all(e.path(), ec);
    }
    fs::create_directories(root, ec);
  }
  return root;
}

// Returns `dir` once it holds a complete dataset (station.json), calling `render(dir)` under the
// dataset's lock if no process made it yet. Empty string when the render failed.
inline std::string sharedRender(const std::filesystem::path& dir, const std::function<bool(const std::string&)>& render) {
  namespace fs = std::filesystem;
  if (fs::exists(dir / "station.json")) return dir.string();
  std::error_code ec;
  fs::create_directories(dir.parent_path(), ec);
  const std::string lock = dir.string() + ".lock";
  const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR, 0644);
  if (fd >= 0) ::flock(fd, LOCK_EX);
  bool ok = fs::exists(dir / "station.json");
  if (!ok) {
    fs::remove_all(dir, ec);  // a render that died half-way leaves no station.json
    ok = render(dir.string()) && fs::exists(dir / "station.json");
  }
  if (fd >= 0) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
  }
  return ok ? dir.string() : std::string();
}

// A name for a render's folder: readable `label` plus a hash of everything that defines it.
inline std::string renderKey(const std::string& label, const std::string& definition) {
  char h[20];
  std::snprintf(h, sizeof h, "%016zx", std::hash<std::string>{}(definition));
  return label + "_" + h;
}

}  // namespace pm::test
