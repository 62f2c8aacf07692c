#include "apps/panelmark/cli.h"

#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace pm::cli {

std::string Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end() && !it->second.empty()) return it->second.back();
  auto d = defaults_.find(name);
  return d != defaults_.end() ? d->second : std::string();
}

const std::vector<std::string>& Args::getAll(const std::string& name) const {
  static const std::vector<std::string> kEmpty;
  auto it = values_.find(name);
  return it != values_.end() ? it->second : kEmpty;
}

Expected<double> Args::number(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0)
    return makeError("option --" + name + ": '" + v + "' is not a number");
  return d;
}

Expected<long> Args::integer(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0)
    return makeError("option --" + name + ": '" + v + "' is not a whole number");
  return d;
}

struct Parser {
  static Expected<Args> parse(const Command& cmd, const std::vector<std::string>& argv,
                              size_t first) {
    Args a;
    for (const auto& o : cmd.options)
      if (!o.default_value.empty()) a.defaults_[o.name] = o.default_value;
    for (size_t i = first; i < argv.size(); ++i) {
      const std::string& tok = argv[i];
      if (tok.rfind("--", 0) != 0 || tok == "--") {
        a.positionals_.push_back(tok);
        continue;
      }
      std::string name = tok.substr(2), value;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const Option* opt = nullptr;
      for (const auto& o : cmd.options)
        if (o.name == name) opt = &o;
      if (!opt) return makeError("unknown option --" + name);
      if (opt->value_name.empty()) {
        if (inline_value) return makeError("option --" + name + " takes no value");
        value = std::string(1, '1');  // GCC 12 -Wrestrict false positive on = "1"
      } else if (!inline_value) {
        if (i + 1 >= argv.size()) return makeError("option --" + name + " needs a value (" +
                                                   opt->value_name + ")");
        value = argv[++i];
      }
      auto& slot = a.values_[name];
      if (!opt->repeated && !slot.empty())
        return makeError("option --" + name + " given more than once");
      slot.push_back(value);
    }
    for (const auto& o : cmd.options)
      if (o.required && !a.has(o.name)) return makeError("missing required option --" + o.name);
    const int np = static_cast<int>(a.positionals_.size());
    if (np < cmd.min_positionals)
      return makeError("missing argument " + cmd.positional_usage);
    if (np > cmd.max_positionals)
      return makeError("unexpected argument '" + a.positionals_[cmd.max_positionals] + "'");
    return a;
  }
};

std::string helpText(const Command& cmd, const std::string& path) {
  std::ostringstream s;
  s << "Usage: " << path;
  if (!cmd.subcommands.empty()) s << " <command>";
  if (!cmd.options.empty()) s << " [options]";
  if (!cmd.positional_usage.empty()) s << " " << cmd.positional_usage;
  s << "\n\n" << cmd.summary << "\n";
  if (!cmd.details.empty()) s << "\n" << cmd.details << "\n";
  if (!cmd.subcommands.empty()) {
    s << "\nCommands:\n";
    for (const auto& sub : cmd.subcommands) {
      std::string n = "  " + sub.name;
      n.resize(std::max<size_t>(n.size() + 2, 16), ' ');
      s << n << sub.summary << "\n";
    }
    s << "\nRun '" << path << " <command> --help' for a command's options.\n";
  }
  // Every command has at least --help, so every help text has the same "Options:" block.
  s << "\nOptions:\n";
  for (const auto& o : cmd.options) {
    std::string n = "  --" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    n.resize(std::max<size_t>(n.size() + 2, 30), ' ');
    s << n << o.help;
    if (o.required) s << " (required)";
    if (!o.default_value.empty()) s << " [default: " << o.default_value << "]";
    if (o.repeated) s << " (repeatable)";
    s << "\n";
  }
  s << "  --help                      show this help\n";
  return s.str();
}

int fail(const std::string& message) {
  std::cerr << "panelmark: error: " << message << "\n";
  return kExitFailure;
}

int usageError(const std::string& path, const std::string& message) {
  std::cerr << path << ": " << message << "\nRun '" << path << " --help' for usage.\n";
  return kExitUsage;
}

int dispatch(const Command& cmd, const std::string& path, const std::vector<std::string>& argv,
             size_t first) {
  for (size_t i = first; i < argv.size(); ++i) {
    if (argv[i] == "--help" || argv[i] == "-h") {
      // Only when it is this command's own --help, not a later subcommand's.
      bool before_sub = true;
      for (size_t j = first; j < i; ++j)
        for (const auto& sub : cmd.subcommands)
          if (argv[j] == sub.name) before_sub = false;
      if (before_sub) {
        std::cout << helpText(cmd, path);
        return kExitOk;
      }
    }
  }
  if (!cmd.subcommands.empty()) {
    if (first >= argv.size()) {
      if (!cmd.run) return usageError(path, "a command is required");
    } else {
      for (const auto& sub : cmd.subcommands)
        if (argv[first] == sub.name) return dispatch(sub, path + " " + sub.name, argv, first + 1);
      if (!cmd.run || argv[first].rfind("--", 0) != 0)
        return usageError(path, "unknown command '" + argv[first] + "'");
    }
  }
  auto args = Parser::parse(cmd, argv, first);
  if (!args) return usageError(path, args.message());
  try {
    return cmd.run(*args);
  } catch (const std::exception& e) {
    // The engine reports bad input as values; anything thrown is a bug or a system failure.
    return fail(std::string("unexpected failure: ") + e.what());
  }
}

}  // namespace pm::cli
