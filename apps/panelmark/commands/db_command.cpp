// panelmark db: create, check, list, export and import the station store (db/store.h).

#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "db/panel_type_archive.h"
#include "db/store.h"

namespace pm::cli {
namespace {

nlohmann::json jsonOrText(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  return j.is_discarded() ? nlohmann::json(text) : j;
}

Status maybeWriteJson(const Args& a, const nlohmann::json& j) {
  if (!a.has("json")) return {};
  return writeJsonFile(j, a.get("json"));
}

int runInit(const Args& a) {
  const std::string dir = a.get("store");
  int64_t before = -1;
  if (auto peek = db::Database::open(dir + "/" + db::kStoreFileName, db::OpenFlags::ReadOnly); peek)
    if (auto v = peek->queryInt("PRAGMA user_version"); v) before = *v;
  auto store = db::Store::open(dir, db::OpenMode::Create);
  if (!store) return fail(store.message());
  if (before < 0) std::cout << "created the store " << store->dir() << " (schema version " << db::Store::kSchemaVersion << ")\n";
  else if (before < db::Store::kSchemaVersion)
    std::cout << "migrated the store " << store->dir() << " from schema version " << before << " to "
              << db::Store::kSchemaVersion << "\n";
  else std::cout << "the store " << store->dir() << " is up to date (schema version " << before << ")\n";
  nlohmann::json j{{"store", store->dir()}, {"schema_version", db::Store::kSchemaVersion},
                   {"previous_version", before < 0 ? nlohmann::json() : nlohmann::json(before)}};
  if (auto s = maybeWriteJson(a, j); !s) return fail(s.message());
  return kExitOk;
}

int runCheck(const Args& a) {
  auto store = db::Store::open(a.get("store"), db::OpenMode::ReadOnly);
  if (!store) {
    (void)maybeWriteJson(a, {{"store", a.get("store")}, {"ok", false}, {"problems", {store.message()}}});
    return fail(store.message());
  }
  auto problems = store->check();
  if (!problems) return fail(problems.message());
  nlohmann::json j{{"store", store->dir()}, {"ok", problems->empty()}, {"problems", *problems}};
  if (auto s = maybeWriteJson(a, j); !s) return fail(s.message());
  if (problems->empty()) {
    std::cout << store->dbPath() << ": ok (integrity check passed, every referenced file exists)\n";
    return kExitOk;
  }
  for (const auto& p : *problems) std::cerr << "problem: " << p << "\n";
  return fail(std::to_string(problems->size()) + " problem(s) found in the store " + store->dir());
}

int runList(const Args& a) {
  auto store = db::Store::open(a.get("store"), db::OpenMode::ReadOnly);
  if (!store) return fail(store.message());
  auto limit = a.integer("runs");
  if (!limit) return usageError("panelmark db list", limit.message());
  auto types = store->listPanelTypes();
  if (!types) return fail(types.message());
  auto cals = store->listCalibrations();
  if (!cals) return fail(cals.message());
  auto runs = store->listRuns({.limit = *limit});
  if (!runs) return fail(runs.message());

  nlohmann::json j{{"store", store->dir()}, {"panel_types", nlohmann::json::array()},
                   {"calibrations", nlohmann::json::array()}, {"runs", nlohmann::json::array()}};
  std::cout << "panel types (" << types->size() << "):\n";
  for (const auto& p : *types) {
    std::cout << "  " << p.name << "  MFs " << p.mf_count << "  init " << p.init_folder << "  updated " << p.updated_at << "\n";
    j["panel_types"].push_back({{"id", p.id}, {"name", p.name}, {"init_folder", p.init_folder}, {"mf_count", p.mf_count},
                                {"options", jsonOrText(p.options_json)}, {"created_at", p.created_at},
                                {"updated_at", p.updated_at}});
  }
  std::cout << "calibrations (" << cals->size() << "):\n";
  for (const auto& c : *cals) {
    std::cout << "  #" << c.id << " " << c.kind << (c.active ? " [active] " : " ") << c.file << "  by " << c.created_by
              << " at " << c.created_at << "\n";
    j["calibrations"].push_back({{"id", c.id}, {"kind", c.kind}, {"file", c.file}, {"active", c.active},
                                 {"metrics", jsonOrText(c.metrics_json)}, {"created_by", c.created_by},
                                 {"created_at", c.created_at}});
  }
  std::cout << "runs (" << runs->size() << (*limit >= 0 ? ", newest first, at most " + std::to_string(*limit) : std::string())
            << "):\n";
  for (const auto& r : *runs) {
    std::cout << "  #" << r.id << " " << r.status << " started " << r.started_at << "  panel type " << r.panel_type_id
              << "  " << r.summary_json << "\n";
    j["runs"].push_back({{"id", r.id}, {"panel_type_id", r.panel_type_id}, {"calibration_ids", r.calibration_ids},
                         {"source_dataset", r.source_dataset}, {"started_at", r.started_at},
                         {"ended_at", r.ended_at}, {"status", r.status}, {"summary", jsonOrText(r.summary_json)}});
  }
  if (auto s = maybeWriteJson(a, j); !s) return fail(s.message());
  return kExitOk;
}

int runExport(const Args& a) {
  auto store = db::Store::open(a.get("store"), db::OpenMode::ReadOnly);
  if (!store) return fail(store.message());
  auto r = db::exportPanelType(*store, a.get("panel-type"), a.get("out"));
  if (!r) return fail(r.message());
  std::cout << "exported panel type '" << r->panel_type << "' (" << r->files << " files, " << r->bytes << " bytes) to "
            << a.get("out") << "\n";
  if (auto s = maybeWriteJson(a, {{"panel_type", r->panel_type}, {"files", r->files}, {"bytes", r->bytes},
                                  {"archive", a.get("out")}});
      !s)
    return fail(s.message());
  return kExitOk;
}

int runImport(const Args& a) {
  auto store = db::Store::open(a.get("store"), db::OpenMode::ReadWrite);
  if (!store) return fail(store.message());
  auto r = db::importPanelType(*store, a.get("archive"), {.replace = a.has("replace")});
  if (!r) return fail(r.message());
  std::cout << "imported panel type '" << r->panel_type << "' (" << r->files << " files, " << r->bytes << " bytes) into "
            << store->dir() << "\n";
  if (auto s = maybeWriteJson(a, {{"panel_type", r->panel_type}, {"files", r->files}, {"bytes", r->bytes},
                                  {"store", store->dir()}});
      !s)
    return fail(s.message());
  return kExitOk;
}

Option storeOption() { return {"store", "DIR", "the store folder (holds panelmark.db)", false, true}; }
Option jsonOption(const std::string& what) { return {"json", "FILE", "write " + what + " as JSON"}; }

}  // namespace

Command makeDbCommand() {
  Command init{.name = "init",
               .summary = "Create a store, or migrate an existing one to the current schema.",
               .options = {storeOption(), jsonOption("the schema versions")},
               .run = runInit};
  Command check{.name = "check",
                .summary = "Integrity check of panelmark.db and of every file it refers to.",
                .options = {storeOption(), jsonOption("the problems found")},
                .details = "Exit code 1 when any problem is found; each is printed on stderr.",
                .run = runCheck};
  Command list{.name = "list",
               .summary = "Panel types, calibrations and runs with their summaries.",
               .options = {storeOption(), jsonOption("the listing"),
                           {"runs", "N", "list at most N runs, newest first (-1 = all)", false, false, "-1"}},
               .run = runList};
  Command exp{.name = "export",
              .summary = "Write one panel type with its initialization folder as one archive file.",
              .options = {storeOption(), {"panel-type", "NAME", "the panel type to export", false, true},
                          {"out", "FILE", "archive to write (must not exist)", false, true},
                          jsonOption("what was exported")},
              .details = "The archive is a SQLite archive (sqlar): 'sqlite3 FILE -At' lists it.",
              .run = runExport};
  Command imp{.name = "import",
              .summary = "Add a panel type from an archive made by 'db export' (all or nothing).",
              .options = {storeOption(), {"archive", "FILE", "archive made by 'panelmark db export'", false, true},
                          {"replace", "", "overwrite a panel type of the same name"},
                          jsonOption("what was imported")},
              .run = runImport};
  return Command{.name = "db",
                 .summary = "The station store: init, check, list, export, import.",
                 .subcommands = {init, check, list, exp, imp}};
}

}  // namespace pm::cli
