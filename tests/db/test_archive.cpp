// Moving a panel type between stores as one archive, through the library and `panelmark db`.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "db/panel_type_archive.h"
#include "db/store.h"
#include "tests/db/db_test_util.h"

namespace fs = std::filesystem;
using namespace pm::db;
using pm::db::test::fileBytes;
using pm::db::test::ScratchDir;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// An initialization folder as set-up writes it: images, a YAML file, a nested folder.
void writeInitFolder(const fs::path& dir) {
  fs::create_directories(dir / "patches");
  std::ofstream(dir / "init.yaml") << "mf_count: 3\nmfs: [[1,2],[3,4],[5,6]]\n";
  std::string png(3000, '\0');
  for (size_t i = 0; i < png.size(); ++i) png[i] = static_cast<char>(i * 37 % 256);
  std::ofstream(dir / "left.png", std::ios::binary) << png;
  std::ofstream(dir / "patches" / "mf_0.bin", std::ios::binary) << std::string(121, '\1');
  fs::create_directories(dir / "empty");
}

// Every file below `dir` with its bytes, relative names.
std::map<std::string, std::vector<char>> snapshot(const fs::path& dir) {
  std::map<std::string, std::vector<char>> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? fileBytes(e.path()) : std::vector<char>{'D'};
  return out;
}

struct TwoStores {
  ScratchDir a, b, work;
  TwoStores() {
    auto s = Store::open(a.path());
    writeInitFolder(a / "init/door-left");
    EXPECT_TRUE(s->upsertPanelType({.name = "door-left", .init_folder = "init/door-left", .mf_count = 3,
                                    .options_json = R"({"arrival_camera":"L"})"}).ok());
    EXPECT_TRUE(Store::open(b.path()).ok());
  }
};

}  // namespace

TEST(PanelTypeArchive, ExportImportRoundTripsRecordAndFiles) {
  TwoStores t;
  const std::string archive = t.work / "door-left.pmpt";
  {
    auto s = Store::open(t.a.path(), OpenMode::ReadOnly);
    auto r = exportPanelType(*s, "door-left", archive);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->files, 3u);
    EXPECT_EQ(r->bytes, fs::file_size(t.a / "init/door-left/init.yaml") + 3000 + 121);
    // One self-contained file, readable by any SQLite (sqlite3 -A lists it).
    auto db = Database::open(archive, OpenFlags::ReadOnly);
    EXPECT_EQ(*db->queryInt("SELECT count(*) FROM sqlar WHERE data IS NOT NULL"), 3);
    EXPECT_FALSE(exportPanelType(*s, "door-left", archive).ok());  // never overwrites
    EXPECT_FALSE(exportPanelType(*s, "no-such-type", t.work / "x.pmpt").ok());
  }
  auto b = Store::open(t.b.path(), OpenMode::ReadWrite);
  auto r = importPanelType(*b, archive);
  ASSERT_TRUE(r.ok()) << r.message();
  auto pt = **b->panelType("door-left");
  EXPECT_EQ(pt.mf_count, 3);
  EXPECT_EQ(nlohmann::json::parse(pt.options_json), nlohmann::json::parse(R"({"arrival_camera":"L"})"));
  EXPECT_EQ(snapshot(b->resolve(pt.init_folder)), snapshot(t.a / "init/door-left"));
  EXPECT_TRUE(b->check()->empty());
  EXPECT_EQ((*b->audit(1))[0].action, "panel_type.import");
}

TEST(PanelTypeArchive, ImportRefusesToOverwriteUnlessAskedAndReplacesAtomically) {
  TwoStores t;
  const std::string archive = t.work / "door-left.pmpt";
  {
    auto a = Store::open(t.a.path());
    ASSERT_TRUE(exportPanelType(*a, "door-left", archive).ok());
  }
  auto b = Store::open(t.b.path(), OpenMode::ReadWrite);
  ASSERT_TRUE(importPanelType(*b, archive).ok());
  const auto first = **b->panelType("door-left");
  const auto first_files = snapshot(b->resolve(first.init_folder));

  auto again = importPanelType(*b, archive);
  ASSERT_FALSE(again.ok());
  EXPECT_TRUE(contains(again.message(), "already exists")) << again.message();
  EXPECT_EQ((**b->panelType("door-left")).init_folder, first.init_folder);
  EXPECT_EQ(snapshot(b->resolve(first.init_folder)), first_files);

  // A failure while committing (forced: the audit insert aborts) leaves record and files as
  // they were, and no half-imported folder behind.
  ASSERT_TRUE(b->database().exec("CREATE TEMP TRIGGER no_audit BEFORE INSERT ON audit "
                                 "BEGIN SELECT RAISE(ABORT, 'simulated failure'); END").ok());
  const auto folders_before = snapshot(t.b / "panel_types");
  auto failed = importPanelType(*b, archive, {.replace = true});
  ASSERT_FALSE(failed.ok());
  EXPECT_TRUE(contains(failed.message(), "unchanged")) << failed.message();
  EXPECT_EQ(snapshot(t.b / "panel_types"), folders_before);
  EXPECT_EQ((**b->panelType("door-left")).init_folder, first.init_folder);
  ASSERT_TRUE(b->database().exec("DROP TRIGGER no_audit").ok());

  auto replaced = importPanelType(*b, archive, {.replace = true});
  ASSERT_TRUE(replaced.ok()) << replaced.message();
  const auto second = **b->panelType("door-left");
  EXPECT_NE(second.init_folder, first.init_folder);
  EXPECT_EQ(second.id, first.id);  // runs that refer to it stay attached
  EXPECT_EQ(snapshot(b->resolve(second.init_folder)), first_files);
  EXPECT_FALSE(fs::exists(b->resolve(first.init_folder)));  // the replaced import's folder is gone
}

TEST(PanelTypeArchive, DamagedOrHostileArchivesAreRefusedWithoutSideEffects) {
  TwoStores t;
  auto b = Store::open(t.b.path(), OpenMode::ReadWrite);
  // Not an archive at all.
  { std::ofstream(t.work / "junk.pmpt") << "junk"; }
  auto junk = importPanelType(*b, t.work / "junk.pmpt");
  ASSERT_FALSE(junk.ok());
  EXPECT_TRUE(contains(junk.message(), t.work / "junk.pmpt")) << junk.message();
  // A member that tries to escape the initialization folder.
  const std::string evil = t.work / "evil.pmpt";
  {
    auto a = Store::open(t.a.path());
    ASSERT_TRUE(exportPanelType(*a, "door-left", evil).ok());
  }
  {
    auto db = Database::open(evil, OpenFlags::ReadWrite);
    ASSERT_TRUE(db->exec("INSERT INTO sqlar VALUES('init/../../escaped.txt', 33188, 0, 3, 'bad')").ok());
  }
  auto r = importPanelType(*b, evil);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.message(), "unsafe")) << r.message();
  EXPECT_FALSE(fs::exists(t.b / "escaped.txt"));
  EXPECT_FALSE(fs::exists(t.b.path() + "/../escaped.txt"));
  EXPECT_FALSE(b->panelType("door-left")->has_value());
  EXPECT_TRUE(fs::is_empty(t.b / "panel_types"));
}

// ---------------------------------------------------------------- the command line

namespace {

struct CliResult {
  int code;
  std::string out;
};

CliResult panelmark(const std::string& args) {
  const std::string cmd = pm::db::test::binDir() + "/panelmark " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace

TEST(DbCommand, InitListCheckExportImport) {
  ScratchDir a, b, work;
  auto r = panelmark("db init --store " + a.path());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "created the store")) << r.out;
  r = panelmark("db init --store " + a.path());
  EXPECT_TRUE(contains(r.out, "up to date")) << r.out;
  {
    auto s = Store::open(a.path());
    writeInitFolder(a / "init/fender");
    auto pt = s->upsertPanelType({.name = "fender", .init_folder = "init/fender", .mf_count = 3});
    ASSERT_TRUE(s->addCalibration({.kind = kCalibStereo, .file = "rig.yaml", .active = true}).ok());
    auto run = s->beginRun({.panel_type_id = *pt, .source_dataset = "sim/a"});
    ASSERT_TRUE(s->finishRun(*run, kRunCompleted, R"({"frames":300,"rmse_mm":0.8})").ok());
  }
  // check: the calibration file is missing -> exit 1 naming it; then present -> 0.
  r = panelmark("db check --store " + a.path() + " --json " + work / "check.json");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, a / "rig.yaml")) << r.out;
  auto check = nlohmann::json::parse(std::ifstream(work / "check.json"));
  EXPECT_FALSE(check["ok"].get<bool>());
  EXPECT_EQ(check["problems"].size(), 1u);
  { std::ofstream(a / "rig.yaml") << "rig"; }
  r = panelmark("db check --store " + a.path());
  EXPECT_EQ(r.code, 0) << r.out;

  r = panelmark("db list --store " + a.path() + " --json " + work / "list.json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "fender")) << r.out;
  auto list = nlohmann::json::parse(std::ifstream(work / "list.json"));
  ASSERT_EQ(list["runs"].size(), 1u);
  EXPECT_EQ(list["runs"][0]["summary"]["rmse_mm"].get<double>(), 0.8);
  EXPECT_EQ(list["runs"][0]["status"], "completed");
  EXPECT_TRUE(list["calibrations"][0]["active"].get<bool>());

  const std::string archive = work / "fender.pmpt";
  r = panelmark("db export --store " + a.path() + " --panel-type fender --out " + archive);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(panelmark("db init --store " + b.path()).code, 0);
  r = panelmark("db import --store " + b.path() + " --archive " + archive);
  ASSERT_EQ(r.code, 0) << r.out;
  r = panelmark("db import --store " + b.path() + " --archive " + archive);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "already exists")) << r.out;
  r = panelmark("db import --store " + b.path() + " --archive " + archive + " --replace");
  EXPECT_EQ(r.code, 0) << r.out;
  r = panelmark("db check --store " + b.path());
  EXPECT_EQ(r.code, 0) << r.out;

  // Usage and runtime errors.
  EXPECT_EQ(panelmark("db list").code, 2);
  r = panelmark("db list --store " + work / "nowhere");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, work / "nowhere")) << r.out;
}
