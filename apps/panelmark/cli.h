#pragma once
// The command-line framework: one Command per subcommand file, each calling engine controllers.
// Exit codes: 0 success, 1 runtime failure, 2 usage error. Errors go to stderr.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/expected.h"

namespace pm::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct Option {
  std::string name;        // without the leading "--"
  std::string value_name;  // empty for a flag
  std::string help;
  bool repeated = false;   // may be given several times (e.g. --set key=value)
  bool required = false;
  std::string default_value;
};

class Args {
 public:
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  // The last value given, or the option's default, or "".
  std::string get(const std::string& name) const;
  const std::vector<std::string>& getAll(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  // Typed access; a malformed value is a usage error naming the option.
  Expected<double> number(const std::string& name) const;
  Expected<long> integer(const std::string& name) const;

 private:
  friend struct Parser;
  std::map<std::string, std::vector<std::string>> values_;
  std::map<std::string, std::string> defaults_;
  std::vector<std::string> positionals_;
};

struct Command {
  std::string name;
  std::string summary;                 // one line, for the parent's listing
  std::string positional_usage;        // e.g. "FILE", shown in the usage line
  int min_positionals = 0;
  int max_positionals = 0;
  std::vector<Option> options;
  std::vector<Command> subcommands;    // e.g. "db init", "calibrate stereo"
  std::string details;                 // extra paragraphs for --help
  std::function<int(const Args&)> run; // empty when only subcommands exist
};

// Runs `cmd` on argv[first..]: handles --help, parsing, usage errors and dispatch.
int dispatch(const Command& cmd, const std::string& path, const std::vector<std::string>& argv,
             size_t first);

std::string helpText(const Command& cmd, const std::string& path);

// Reports a runtime failure on stderr and returns kExitFailure.
int fail(const std::string& message);
// Reports a usage error on stderr and returns kExitUsage.
int usageError(const std::string& path, const std::string& message);

}  // namespace pm::cli
