// The panelmark binary as a user runs it: exit codes, help, errors on stderr.

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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
