// The panelmark binary as a user runs it: exit codes, help, errors on stderr.

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/geometry/rig_file.h"
#include "tests/apps/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using pm_test::Run;
using pm_test::panelmark;

TEST(Cli, VersionAndHelp) {
  auto v = panelmark("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("panelmark ", 0), 0u) << v.out;
  auto h = panelmark("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("rig"), std::string::npos);
  EXPECT_NE(h.out.find("demo"), std::string::npos);
  auto sub = panelmark("rig check --help");
  EXPECT_EQ(sub.code, 0);
  EXPECT_NE(sub.out.find("--json"), std::string::npos);
}

// The option names listed under "Options:" in a --help text (without --help itself), and the
// subcommand names listed under "Commands:".
struct HelpListing {
  std::map<std::string, std::string> options;  // name -> its help line
  std::vector<std::string> commands;
  bool has_options_heading = false;
};

HelpListing parseHelp(const std::string& text) {
  HelpListing h;
  std::istringstream in(text);
  std::string line, block;
  const std::regex option_line(R"(^  --([A-Za-z][A-Za-z-]*)\b.*)"), command_line(R"(^  ([a-z]+)  .*)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line == "Options:" || line == "Commands:") {
      block = line;
      h.has_options_heading |= line == "Options:";
      continue;
    }
    if (line.empty()) block.clear();
    if (block == "Options:" && std::regex_match(line, m, option_line) && m[1] != "help")
      h.options[m[1]] = line;
    if (block == "Commands:" && std::regex_match(line, m, command_line)) h.commands.push_back(m[1]);
  }
  return h;
}

// Every help text has the same layout: a usage line and an "Options:" block ending in --help.
TEST(Cli, EveryHelpHasAnOptionsBlock) {
  std::vector<std::string> paths{""};
  for (size_t i = 0; i < paths.size(); ++i) {
    auto r = panelmark(paths[i] + " --help");
    ASSERT_EQ(r.code, 0) << "'" << paths[i] << " --help': " << r.err;
    EXPECT_EQ(r.out.rfind("Usage: panelmark", 0), 0u) << paths[i];
    const auto h = parseHelp(r.out);
    EXPECT_TRUE(h.has_options_heading) << "'panelmark" << paths[i] << " --help' has no Options: block";
    EXPECT_NE(r.out.find("\n  --help "), std::string::npos) << paths[i];
    for (const auto& c : h.commands) paths.push_back(paths[i] + " " + c);
  }
  EXPECT_GT(paths.size(), 15u);  // the root, 4 groups and their subcommands
  EXPECT_NE(panelmark("--help").out.find("--version"), std::string::npos);
}

// README.md's command reference says "the --help of each command says the same": every command
// there exists, with exactly the options its --help lists, and the defaults it states ("=X").
TEST(Cli, ReadmeCommandReferenceMatchesHelp) {
  std::ifstream in("README.md");  // tests run from the repository root
  ASSERT_TRUE(in) << "README.md not found in " << fs::current_path();
  std::string line;
  while (std::getline(in, line) && line.find("Every option of every command") == std::string::npos) {}
  while (std::getline(in, line) && line != "```text") {}
  ASSERT_EQ(line, "```text") << "README.md: no ```text block after 'Every option of every command'";
  // Each entry starts with "panelmark <words>" and runs to the next entry or blank line.
  std::map<std::string, std::string> entries;  // command path ("calibrate stereo") -> its text
  std::map<std::string, std::string> group_common;  // "calibrate" -> "every calibrate command also takes: ..."
  std::string current;
  const std::regex common_line(R"(every ([a-z]+) command also takes:(.*))");
  std::smatch m;
  while (std::getline(in, line) && line != "```") {
    if (line.rfind("panelmark ", 0) == 0) {
      std::istringstream words(line.substr(10));
      std::string w;
      current.clear();
      while (words >> w && std::regex_match(w, std::regex("[a-z]+"))) current += (current.empty() ? "" : " ") + w;
    } else if (line.empty()) {
      current.clear();
      continue;
    }
    if (current.empty()) continue;
    entries[current] += line + "\n";
    if (std::regex_search(line, m, common_line)) group_common[m[1]] += m[2].str();
  }
  ASSERT_GT(entries.size(), 15u) << "README.md's command reference was not found or not parsed";

  // The commands --help lists, recursively, are exactly README's.
  std::set<std::string> help_paths;
  std::vector<std::string> todo{""};
  for (size_t i = 0; i < todo.size(); ++i) {
    const auto h = parseHelp(panelmark(todo[i] + " --help").out);
    if (!todo[i].empty() && h.commands.empty()) help_paths.insert(todo[i].substr(1));
    for (const auto& c : h.commands) todo.push_back(todo[i] + " " + c);
  }
  std::set<std::string> readme_paths;
  for (const auto& [p, text] : entries) readme_paths.insert(p);
  EXPECT_EQ(readme_paths, help_paths);

  const std::regex option_token(R"(--([A-Za-z][A-Za-z-]*))");
  const std::regex default_token(R"(\[--([A-Za-z][A-Za-z-]*) [^\]=]*=([^\] ]+)\])");
  for (const auto& [path, entry] : entries) {
    // `quoted` spans name other commands (e.g. "a `sim --scenario calib-*` session").
    std::string text = std::regex_replace(entry, std::regex("`[^`]*`"), "");
    if (auto g = group_common.find(path.substr(0, path.find(' '))); g != group_common.end()) text += g->second;
    std::set<std::string> readme_options;
    for (std::sregex_iterator it(text.begin(), text.end(), option_token), end; it != end; ++it)
      if ((*it)[1] != "help") readme_options.insert((*it)[1]);
    const auto help = parseHelp(panelmark(path + " --help").out);
    std::set<std::string> help_options;
    for (const auto& [name, help_line] : help.options) help_options.insert(name);
    EXPECT_EQ(readme_options, help_options) << "README.md vs 'panelmark " << path << " --help'";
    for (std::sregex_iterator it(text.begin(), text.end(), default_token), end; it != end; ++it) {
      const std::string name = (*it)[1], value = (*it)[2];
      auto o = help.options.find(name);
      if (o == help.options.end()) continue;  // reported above
      const std::string said = "[default: " + value;
      const auto at = o->second.find(said);
      const bool same = at != std::string::npos && at + said.size() < o->second.size() &&
                        (o->second[at + said.size()] == ']' || o->second[at + said.size()] == ';');
      EXPECT_TRUE(same) << "README.md says " << path << " --" << name << " defaults to " << value
                        << "; --help says: " << o->second;
    }
  }
}

TEST(Cli, UsageErrorsExitTwoOnStderr) {
  auto none = panelmark("");
  EXPECT_EQ(none.code, 2);
  auto unknown = panelmark("frobnicate");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("unknown command 'frobnicate'"), std::string::npos) << unknown.err;
  auto opt = panelmark("rig check --bogus x.yml");
  EXPECT_EQ(opt.code, 2);
  EXPECT_NE(opt.err.find("--bogus"), std::string::npos);
  auto missing = panelmark("rig default");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("--out"), std::string::npos);
  EXPECT_TRUE(missing.out.empty());
}

TEST(Cli, RuntimeFailureExitsOneNamingTheInput) {
  auto r = panelmark("rig check /nonexistent/rig.yml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/rig.yml"), std::string::npos) << r.err;
}

TEST(Cli, RigDefaultThenCheckWritesJson) {
  const fs::path dir = fs::temp_directory_path() / ("pm_cli_rig_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string rig = (dir / "sls.yml").string(), json = (dir / "sls.json").string();
  ASSERT_EQ(panelmark("rig default --which sls --out " + rig).code, 0);
  auto loaded = pm::readRigFile(rig);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(loaded->left.width, 1392);
  auto c = panelmark("rig check " + rig + " --json " + json);
  EXPECT_EQ(c.code, 0) << c.err;
  std::ifstream in(json);
  const std::string text(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(text.find("\"baseline_m\": 0.3"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(Cli, DemoRunsHeadlessAndReportsAccuracy) {
  const fs::path dir = fs::temp_directory_path() / ("pm_cli_demo_" + std::to_string(::getpid()));
  auto r = panelmark("demo --frames 2 --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "sspme.yml"));
  EXPECT_NE(r.out.find("motion by Arun"), std::string::npos) << r.out;
  // The simulated door-all dataset is complete and summarised in one paragraph.
  EXPECT_TRUE(fs::exists(dir / "door-all" / "station.json"));
  EXPECT_TRUE(fs::exists(dir / "door-all" / "frames" / "000001_R.png"));
  EXPECT_NE(r.out.find("rendered 2 stereo frame pairs of scenario door-all"), std::string::npos) << r.out;
  // The estimator ran on it through the station sessions and the run is in the demo store.
  EXPECT_NE(r.out.find("estimator: panel type 'door' set up"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run 1 completed, 2 frames"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "store" / "panelmark.db"));
  fs::remove_all(dir);
}

TEST(Cli, SimListsScenariosAndRejectsBadSettingsWithUsageErrors) {
  auto list = panelmark("sim --list");
  EXPECT_EQ(list.code, 0) << list.err;
  for (const char* n : {"door-clean", "door-all", "fender-people", "calib-stereo", "calib-wand", "calib-robot"})
    EXPECT_NE(list.out.find(n), std::string::npos) << n;
  const fs::path dir = fs::temp_directory_path() / ("pm_cli_sim_" + std::to_string(::getpid()));
  auto key = panelmark("sim --scenario door-clean --out " + dir.string() + " --set conveyor.sped=1");
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.err.find("conveyor.sped"), std::string::npos) << key.err;
  auto value = panelmark("sim --scenario door-clean --out " + dir.string() + " --set fps=100");
  EXPECT_EQ(value.code, 2);
  EXPECT_NE(value.err.find("fps"), std::string::npos) << value.err;
  auto scenario = panelmark("sim --scenario door-dirty --out " + dir.string());
  EXPECT_EQ(scenario.code, 2);
  EXPECT_NE(scenario.err.find("door-dirty"), std::string::npos) << scenario.err;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
