#pragma once
// The station store: a folder holding panelmark.db (SQLite, WAL, foreign keys on,
// synchronous=FULL, busy timeout) and the files that do not belong in a database
// (initialization folders, calibration files). Opening it applies the numbered migrations.
// A Store is one connection: use it from one thread at a time. Several Stores (in one or many
// processes) may be open on the same folder; readers never block the writer.
// Schema, array layouts and guarantees: docs/store.md.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"
#include "engine/core/expected.h"

namespace pm::db {

inline constexpr const char* kStoreFileName = "panelmark.db";

enum class OpenMode {
  Create,     // create the folder and the database if missing, migrate to the latest schema
  ReadWrite,  // the database must exist; migrate it if it is older
  ReadOnly,   // the database must exist at the latest schema; nothing is written
};

struct StoreOptions {
  int busy_timeout_ms = 10000;  // how long a connection waits for another one's lock
  std::string user;             // who is acting (audit rows); empty = $USER or "panelmark"
};

struct RunQuery {
  std::optional<int64_t> panel_type_id;
  int64_t limit = -1;           // -1 = all; newest first
};

class Store {
 public:
  static constexpr int kSchemaVersion = 3;

  static Expected<Store> open(const std::string& dir, OpenMode mode = OpenMode::Create,
                              const StoreOptions& options = {});

  const std::string& dir() const { return dir_; }
  std::string dbPath() const;
  const std::string& user() const { return user_; }
  // A path as stored (relative to the store or absolute) made absolute.
  std::string resolve(const std::string& path) const;

  // --- configuration (every change writes an audit row in the same transaction) ---
  Expected<int64_t> addStation(const StationRecord& s);
  Expected<std::vector<StationRecord>> listStations();

  // Adds a calibration; when c.active it also becomes the active one of its kind.
  Expected<int64_t> addCalibration(const CalibrationRecord& c);
  // Atomic: the previously active calibration of `kind` stays active if anything fails
  // (unknown id, id of another kind, disk full).
  Status setActiveCalibration(const std::string& kind, int64_t id);
  Expected<std::optional<CalibrationRecord>> activeCalibration(const std::string& kind);
  Expected<CalibrationRecord> calibration(int64_t id);
  Expected<std::vector<CalibrationRecord>> listCalibrations();

  // Inserts, or updates the panel type of the same name; returns its id.
  Expected<int64_t> upsertPanelType(const PanelTypeRecord& p);
  Expected<std::optional<PanelTypeRecord>> panelType(const std::string& name);
  Expected<PanelTypeRecord> panelType(int64_t id);
  Expected<std::vector<PanelTypeRecord>> listPanelTypes();

  Expected<std::vector<AuditEntry>> audit(int64_t limit = -1);  // newest first
  // For changes made outside these calls (e.g. an import): an audit row of its own.
  Status addAudit(const std::string& action, const std::string& object, const std::string& detail);

  // --- runs ---
  Expected<int64_t> beginRun(const RunRecord& r);
  Status finishRun(int64_t run_id, const std::string& status, const std::string& summary_json);
  Expected<RunRecord> run(int64_t run_id);
  Expected<std::vector<RunRecord>> listRuns(const RunQuery& q = {});

  // Frames and their events in ONE transaction (all or nothing). For a live run prefer the
  // RunRecorder (db/run_recorder.h), which batches these calls on a background thread.
  Status appendFrames(const std::vector<FrameRecord>& frames,
                      const std::vector<EventRecord>& events = {});
  Expected<std::vector<FrameRecord>> frames(int64_t run_id);
  Expected<int64_t> frameCount(int64_t run_id);
  Expected<std::vector<EventRecord>> events(int64_t run_id);

  Expected<int64_t> addDefect(const DefectRecord& d);
  Expected<std::vector<DefectRecord>> defects(int64_t run_id);
  Expected<int64_t> addMark(const MarkRecord& m);
  Expected<std::vector<MarkRecord>> marks(int64_t run_id);

  // --- health ---
  // PRAGMA integrity_check, foreign_key_check and every referenced file/folder exists.
  // Returns the problems found, one readable line each (empty = healthy).
  Expected<std::vector<std::string>> check();

  // The underlying connection, for tools and tests.
  Database& database() { return db_; }

 private:
  Store() = default;
  Status auditInTx(const std::string& action, const std::string& object, const std::string& detail);
  Expected<int64_t> defaultStationId();

  Database db_;
  std::string dir_;
  std::string user_;
};

// The schema migrations, exposed for tests and tools: brings an open database from its
// PRAGMA user_version up to `target` (each step in its own transaction).
Status migrate(Database& db, int target = Store::kSchemaVersion);
// The file's schema version, or an error when it is newer than this panelmark or the file is
// some other program's SQLite database. Reads only.
Expected<int64_t> checkSchemaOwner(Database& db);

}  // namespace pm::db
