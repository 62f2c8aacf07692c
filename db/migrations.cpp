// Numbered schema migrations. A step is never edited once released: stores in the field were
// built by it. New columns/tables go in a new step. PRAGMA user_version = the last step applied;
// each step runs in its own transaction together with its user_version bump, so a crash or a
// full disk leaves the file at the previous version, never half-migrated.

#include <string>
#include <vector>

#include "db/store.h"

namespace pm::db {
namespace {

// 'PMK1': tells a Panelmark store from any other SQLite file.
constexpr int64_t kApplicationId = 0x504D4B31;

const std::vector<std::string>& steps() {
  static const std::vector<std::string> kSteps = {
      // v1: configuration, runs, per-frame results, events, audit.
      R"sql(
PRAGMA application_id = 1347242801;
CREATE TABLE stations(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK(name <> ''),
  description TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL);
INSERT INTO stations(name, created_at) VALUES('station', strftime('%Y-%m-%dT%H:%M:%fZ', 'now'));
CREATE TABLE calibrations(
  id INTEGER PRIMARY KEY,
  station_id INTEGER NOT NULL REFERENCES stations(id) ON DELETE RESTRICT,
  kind TEXT NOT NULL CHECK(kind <> ''),
  file TEXT NOT NULL CHECK(file <> ''),
  metrics_json TEXT NOT NULL DEFAULT '{}' CHECK(json_valid(metrics_json)),
  active INTEGER NOT NULL DEFAULT 0 CHECK(active IN (0, 1)),
  created_by TEXT NOT NULL,
  created_at TEXT NOT NULL);
CREATE UNIQUE INDEX calibrations_one_active_per_kind ON calibrations(kind) WHERE active = 1;
CREATE INDEX calibrations_by_station ON calibrations(station_id);
CREATE TABLE panel_types(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK(name <> ''),
  init_folder TEXT NOT NULL,
  mf_count INTEGER NOT NULL CHECK(mf_count >= 0),
  options_json TEXT NOT NULL DEFAULT '{}' CHECK(json_valid(options_json)),
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL);
CREATE TABLE runs(
  id INTEGER PRIMARY KEY,
  panel_type_id INTEGER NOT NULL REFERENCES panel_types(id) ON DELETE RESTRICT,
  source_dataset TEXT NOT NULL DEFAULT '',
  started_at TEXT NOT NULL,
  ended_at TEXT,
  status TEXT NOT NULL CHECK(status IN ('running', 'completed', 'failed', 'aborted')),
  summary_json TEXT NOT NULL DEFAULT '{}' CHECK(json_valid(summary_json)));
CREATE INDEX runs_by_panel_type ON runs(panel_type_id);
CREATE TABLE run_calibrations(
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  calibration_id INTEGER NOT NULL REFERENCES calibrations(id) ON DELETE RESTRICT,
  PRIMARY KEY(run_id, calibration_id)) WITHOUT ROWID;
CREATE INDEX run_calibrations_by_calibration ON run_calibrations(calibration_id);
CREATE TABLE frames(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  frame_index INTEGER NOT NULL,
  t REAL NOT NULL,
  state TEXT NOT NULL,
  mf_left BLOB NOT NULL CHECK(length(mf_left) % 16 = 0),
  mf_right BLOB NOT NULL CHECK(length(mf_right) % 16 = 0),
  mf_3d BLOB NOT NULL CHECK(length(mf_3d) % 24 = 0),
  motion BLOB NOT NULL CHECK(length(motion) = 96),
  pose BLOB NOT NULL CHECK(length(pose) = 96),
  UNIQUE(run_id, frame_index));
CREATE TABLE events(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  frame_index INTEGER,
  kind TEXT NOT NULL CHECK(kind <> ''),
  view TEXT NOT NULL DEFAULT '',
  mf INTEGER,
  detail TEXT NOT NULL DEFAULT '');
CREATE INDEX events_by_run ON events(run_id, frame_index);
CREATE TABLE audit(
  id INTEGER PRIMARY KEY,
  at TEXT NOT NULL,
  who TEXT NOT NULL,
  action TEXT NOT NULL,
  object TEXT NOT NULL,
  detail TEXT NOT NULL DEFAULT '{}');
)sql",
      // v2: defects transferred from the SLS and the marks sprayed on them.
      R"sql(
CREATE TABLE defects(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  label TEXT NOT NULL DEFAULT '',
  points BLOB NOT NULL CHECK(length(points) % 24 = 0),
  contact BLOB NOT NULL CHECK(length(contact) = 24),
  normal BLOB NOT NULL CHECK(length(normal) = 24),
  triangles BLOB NOT NULL CHECK(length(triangles) % 12 = 0));
CREATE INDEX defects_by_run ON defects(run_id);
CREATE TABLE marks(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  defect_id INTEGER REFERENCES defects(id) ON DELETE SET NULL,
  t REAL NOT NULL,
  target BLOB NOT NULL CHECK(length(target) = 24),
  tcp_pose BLOB NOT NULL CHECK(length(tcp_pose) = 96),
  error_m REAL);
CREATE INDEX marks_by_run ON marks(run_id);
CREATE INDEX marks_by_defect ON marks(defect_id);
)sql",
      // v3: run listings without scanning frames: a frame count kept by triggers (back-filled
      // for runs recorded before), and an index for "newest first".
      R"sql(
ALTER TABLE runs ADD COLUMN frame_count INTEGER NOT NULL DEFAULT 0;
UPDATE runs SET frame_count = (SELECT count(*) FROM frames WHERE frames.run_id = runs.id);
CREATE TRIGGER frames_count_insert AFTER INSERT ON frames BEGIN
  UPDATE runs SET frame_count = frame_count + 1 WHERE id = NEW.run_id;
END;
CREATE TRIGGER frames_count_delete AFTER DELETE ON frames BEGIN
  UPDATE runs SET frame_count = frame_count - 1 WHERE id = OLD.run_id;
END;
CREATE INDEX runs_by_start ON runs(started_at);
)sql",
  };
  return kSteps;
}

}  // namespace

Expected<int64_t> checkSchemaOwner(Database& db) {
  const int latest = static_cast<int>(steps().size());
  auto v = db.queryInt("PRAGMA user_version");
  if (!v) return v.error();
  if (*v > latest)
    return makeError(db.path() + ": the store has schema version " + std::to_string(*v) +
                     " but this panelmark knows versions up to " + std::to_string(latest) +
                     ": use a newer panelmark");
  if (*v > 0) {
    auto app = db.queryInt("PRAGMA application_id");
    if (!app) return app.error();
    if (*app != kApplicationId)
      return makeError(db.path() + ": an SQLite database but not a Panelmark store (application_id " +
                       std::to_string(*app) + ")");
  } else {
    auto tables = db.queryInt("SELECT count(*) FROM sqlite_master");
    if (!tables) return tables.error();
    if (*tables > 0)
      return makeError(db.path() + ": an SQLite database that already holds " + std::to_string(*tables) +
                       " schema objects but is not a Panelmark store; refusing to modify it");
  }
  return *v;
}

Status migrate(Database& db, int target) {
  const int latest = static_cast<int>(steps().size());
  static_assert(Store::kSchemaVersion == 3, "add the migration step with the version bump");
  if (target < 0 || target > latest)
    return makeError(db.path() + ": no migration to schema version " + std::to_string(target));
  auto v = checkSchemaOwner(db);
  if (!v) return v.error();
  for (int64_t next = *v + 1; next <= target; ++next) {
    auto tx = Transaction::begin(db);
    if (!tx) return tx.error();
    if (auto s = db.exec(steps()[static_cast<size_t>(next - 1)]); !s)
      return makeError("migrating to schema version " + std::to_string(next) + ": " + s.message());
    if (auto s = db.exec("PRAGMA user_version = " + std::to_string(next)); !s) return s;
    if (auto s = tx->commit(); !s)
      return makeError("migrating to schema version " + std::to_string(next) + ": " + s.message());
  }
  return {};
}

}  // namespace pm::db
