#pragma once
// Shared helpers of the store tests: scratch folders on the real file system and frames with
// values derived from their index, so that a reader can verify any frame without the writer.

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "db/records.h"

namespace pm::db::test {

// A fresh folder under /tmp, removed when the object dies.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag = "pmdb") {
    std::string tmpl = "/tmp/" + tag + "-XXXXXX";
    path_ = ::mkdtemp(tmpl.data());
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& rel) const { return path_ + "/" + rel; }

 private:
  std::string path_;
};

inline std::vector<char> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Frame `index` of a run with `mf` model features; every value is a function of the index.
inline FrameRecord syntheticFrame(int64_t run_id, int64_t index, int mf = 10) {
  FrameRecord f;
  f.run_id = run_id;
  f.index = index;
  f.t = index / 30.0;
  f.state = index % 50 == 0 ? "reinit" : "tracking";
  for (int k = 0; k < mf; ++k) {
    const double a = 0.1 * index + k;
    f.mf_left.insert(f.mf_left.end(), {100.0 + 10 * k + std::sin(a), 200.0 + std::cos(a)});
    f.mf_right.insert(f.mf_right.end(), {90.0 + 10 * k + std::sin(a), 201.0 + std::cos(a)});
    f.mf_3d.insert(f.mf_3d.end(), {0.01 * k, 0.02 * std::sin(a), 3.1 + 0.001 * index});
  }
  const double c = std::cos(0.001 * index), s = std::sin(0.001 * index);
  f.motion = {c, 0, s, 0, 1, 0, -s, 0, c, 0.0005, 0, 0};
  f.pose = {c, -s, 0, s, c, 0, 0, 0, 1, 0.0005 * index, 0, 0.001};
  return f;
}

inline bool sameFrame(const FrameRecord& a, const FrameRecord& b) {
  return a.run_id == b.run_id && a.index == b.index && a.t == b.t && a.state == b.state &&
         a.mf_left == b.mf_left && a.mf_right == b.mf_right && a.mf_3d == b.mf_3d && a.motion == b.motion &&
         a.pose == b.pose;
}

// The directory of the running test binary: helper executables are built next to it.
inline std::string binDir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
}

}  // namespace pm::db::test

#include <fcntl.h>
#include <sys/wait.h>

namespace pm::db::test {

// A helper process with its stdout on a pipe.
struct ChildProcess {
  pid_t pid = -1;
  int out_fd = -1;

  static ChildProcess spawn(const std::vector<std::string>& argv) {
    int fds[2];
    ChildProcess c;
    if (::pipe2(fds, O_CLOEXEC) != 0) return c;
    c.pid = ::fork();
    if (c.pid == 0) {
      ::dup2(fds[1], 1);
      std::vector<char*> args;
      for (const auto& s : argv) args.push_back(const_cast<char*>(s.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    c.out_fd = fds[0];
    return c;
  }
  // Reads until the child has written at least one full line (or closed its stdout).
  std::string readFirstLine() {
    std::string s;
    char buf[4096];
    while (s.find('\n') == std::string::npos) {
      const ssize_t n = ::read(out_fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      s.append(buf, static_cast<size_t>(n));
    }
    return s;
  }
  // Everything the child wrote, up to its exit (or its death).
  std::string readAll() {
    std::string s;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(out_fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      s.append(buf, static_cast<size_t>(n));
    }
    ::close(out_fd);
    out_fd = -1;
    return s;
  }
  int wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
  }
};

}  // namespace pm::db::test
