#pragma once
// Runs the panelmark binary as a user does: exit code, stdout and stderr.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace pm_test {

namespace fs = std::filesystem;

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

inline Run panelmark(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("pm_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "out").string(), err = (dir / "err").string();
  // ctest sets PANELMARK_BIN; run by hand, the binary sits next to this test.
  const char* env = std::getenv("PANELMARK_BIN");
  const std::string bin = (env ? fs::path(env) : fs::read_symlink("/proc/self/exe").parent_path()).string() +
                          "/panelmark";
  const int status = std::system((bin + " " + args + " >" + out + " 2>" + err).c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  fs::remove_all(dir);
  return r;
}

}  // namespace pm_test
