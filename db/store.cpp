#include "db/store.h"

#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace pm::db {
namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

// Reads the 100-byte SQLite header to reject foreign and truncated files before SQLite touches
// them (SQLite itself would only notice on the first query, or not at all for a truncation
// that spares the pages it happens to read).
Status checkFileHeader(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return makeError(path + ": cannot read its size: " + ec.message());
  if (size == 0) return {};  // an empty file is an empty database: migrations create the schema
  std::ifstream in(path, std::ios::binary);
  unsigned char h[100] = {};
  if (!in) return makeError(path + ": cannot be read: " + std::strerror(errno));
  in.read(reinterpret_cast<char*>(h), sizeof h);
  if (static_cast<size_t>(in.gcount()) < sizeof h || std::memcmp(h, "SQLite format 3", 16) != 0)
    return makeError(path + ": not an SQLite database (no 'SQLite format 3' header; " +
                     std::to_string(size) + " bytes). Restore panelmark.db from a backup or " +
                     "move this file away and run 'panelmark db init'");
  auto be32 = [&](int o) {
    return (uint32_t(h[o]) << 24) | (uint32_t(h[o + 1]) << 16) | (uint32_t(h[o + 2]) << 8) | h[o + 3];
  };
  uint64_t page_size = (uint32_t(h[16]) << 8) | h[17];
  if (page_size == 1) page_size = 65536;
  // The in-header page count is valid when the change counter matches "version valid for".
  // A non-empty -wal file may hold pages not yet copied back, so then only SQLite can judge.
  const std::string wal = path + "-wal";
  const bool wal_pending = fs::exists(wal, ec) && fs::file_size(wal, ec) > 0;
  if (!wal_pending && be32(24) == be32(92)) {
    const uint64_t expected = uint64_t(be32(28)) * page_size;
    if (size < expected)
      return makeError(path + ": truncated: the header says " + std::to_string(expected) +
                       " bytes but the file has " + std::to_string(size) +
                       " (a partial copy?). Restore panelmark.db from a backup");
  }
  return {};
}

std::string defaultUser(const StoreOptions& o) {
  if (!o.user.empty()) return o.user;
  if (const char* u = std::getenv("USER"); u && *u) return u;
  return "panelmark";
}

Status validJson(const std::string& text, const std::string& what) {
  if (!nlohmann::json::accept(text)) return makeError(what + ": not valid JSON: '" + text.substr(0, 80) + "'");
  return {};
}

template <size_t N>
Expected<std::array<double, N>> fixedDoubles(const Statement& st, int col, const std::string& what) {
  auto v = st.columnDoubles(col);
  if (!v) return v.error();
  if (v->size() != N)
    return makeError(what + ": expected " + std::to_string(N) + " float64 values, found " +
                     std::to_string(v->size()));
  std::array<double, N> a{};
  std::copy(v->begin(), v->end(), a.begin());
  return a;
}

#define PM_TRY(expr)               \
  do {                             \
    if (auto _s = (expr); !_s)     \
      return _s.error();           \
  } while (0)

#define PM_TRY_ASSIGN(var, expr)   \
  auto var##_e = (expr);           \
  if (!var##_e) return var##_e.error(); \
  auto& var = *var##_e

}  // namespace

// ------------------------------------------------------------------ open

Expected<Store> Store::open(const std::string& dir, OpenMode mode, const StoreOptions& options) {
  std::error_code ec;
  if (dir.empty()) return makeError("store folder: no folder given");
  if (mode == OpenMode::Create) {
    fs::create_directories(dir, ec);
    if (ec) return makeError(dir + ": cannot create the store folder: " + ec.message());
  } else if (!fs::is_directory(dir, ec)) {
    return makeError(dir + ": no such store folder");
  }
  Store s;
  s.dir_ = fs::absolute(dir, ec).lexically_normal().string();
  if (!s.dir_.empty() && s.dir_.back() == '/') s.dir_.pop_back();
  s.user_ = defaultUser(options);
  const std::string path = s.dbPath();
  const bool exists = fs::exists(path, ec);
  if (!exists && mode != OpenMode::Create)
    return makeError(path + ": no Panelmark store here (run 'panelmark db init --store " + dir + "')");
  if (exists) PM_TRY(checkFileHeader(path));

  OpenFlags flags = mode == OpenMode::ReadOnly ? OpenFlags::ReadOnly
                    : mode == OpenMode::Create ? OpenFlags::ReadWriteCreate
                                               : OpenFlags::ReadWrite;
  auto db = Database::open(path, flags);
  if (!db) {
    if (!exists) return makeError(db.message() + " (is the folder " + s.dir_ + " writable?)");
    return db.error();
  }
  s.db_ = std::move(*db);
  sqlite3_busy_timeout(s.db_.handle(), options.busy_timeout_ms);

  if (mode != OpenMode::ReadOnly && s.db_.readOnly())
    return makeError(path + ": the store is read-only (file, folder or disk not writable); "
                     "nothing was changed. Fix the permissions/mount or open it read-only");
  // The first read: SQLite reports damaged or foreign files here.
  auto first = s.db_.queryInt("SELECT count(*) FROM sqlite_master");
  if (!first && mode == OpenMode::ReadOnly && (s.db_.lastErrorCode() & 0xff) == SQLITE_CANTOPEN &&
      ::access(s.dir_.c_str(), W_OK) != 0) {
    // Read-only media: no -shm can be created, and no writer can exist either.
    auto ro = Database::open(path, OpenFlags::ReadOnlyImmutable);
    if (!ro) return ro.error();
    s.db_ = std::move(*ro);
    first = s.db_.queryInt("SELECT count(*) FROM sqlite_master");
  }
  if (auto& n = first; !n) {
    std::string m = n.message();
    if ((s.db_.lastErrorCode() & 0xff) == SQLITE_CANTOPEN)
      m += " (the store folder " + s.dir_ + " must be writable: WAL mode creates files next to the database)";
    return makeError(m);
  }
  PM_TRY(s.db_.exec("PRAGMA foreign_keys = ON"));
  auto version = checkSchemaOwner(s.db_);  // before anything is written
  if (!version) return version.error();
  if (mode == OpenMode::ReadOnly) {
    if (*version != kSchemaVersion)
      return makeError(path + ": schema version " + std::to_string(*version) + ", this panelmark reads version " +
                       std::to_string(kSchemaVersion) + (*version < kSchemaVersion
                           ? " (open it read-write once to migrate it)" : " (use a newer panelmark)"));
    return s;
  }
  // WAL: readers and the writer do not block each other; FULL: a committed transaction
  // survives a power cut, not only a process crash (costs one fsync per commit, which the
  // RunRecorder's batching amortises).
  {
    auto st = s.db_.prepare("PRAGMA journal_mode = WAL");
    if (!st) return st.error();
    auto row = st->step();
    if (!row) return row.error();
    if (!*row || st->columnText(0) != "wal")
      return makeError(path + ": could not switch to WAL journal mode (got '" +
                       (*row ? st->columnText(0) : std::string()) + "')");
  }
  PM_TRY(s.db_.exec("PRAGMA synchronous = FULL"));
  PM_TRY(migrate(s.db_, kSchemaVersion));
  return s;
}

std::string Store::dbPath() const { return dir_ + "/" + kStoreFileName; }

std::string Store::resolve(const std::string& path) const {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(dir_) / path).lexically_normal().string();
}

// ------------------------------------------------------------------ audit

Status Store::auditInTx(const std::string& action, const std::string& object, const std::string& detail) {
  auto st = db_.cached(std::string("INSERT INTO audit(at, who, action, object, detail) VALUES(") + kNow +
                       ", ?, ?, ?, ?)");
  if (!st) return st.error();
  return (*st)->bind(1, user_).bind(2, action).bind(3, object).bind(4, detail).run();
}

Status Store::addAudit(const std::string& action, const std::string& object, const std::string& detail) {
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  PM_TRY(auditInTx(action, object, detail));
  return tx->commit();
}

Expected<std::vector<AuditEntry>> Store::audit(int64_t limit) {
  auto st = db_.prepare("SELECT id, at, who, action, object, detail FROM audit ORDER BY id DESC LIMIT ?");
  if (!st) return st.error();
  st->bind(1, limit);
  std::vector<AuditEntry> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back({st->columnInt(0), st->columnText(1), st->columnText(2), st->columnText(3),
                   st->columnText(4), st->columnText(5)});
  }
  return out;
}

// ------------------------------------------------------------------ stations

Expected<int64_t> Store::addStation(const StationRecord& r) {
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  auto st = db_.prepare(std::string("INSERT INTO stations(name, description, created_at) VALUES(?, ?, "
                                    "COALESCE(NULLIF(?, ''), ") + kNow + "))");
  if (!st) return st.error();
  PM_TRY(st->bind(1, r.name).bind(2, r.description).bind(3, r.created_at).run());
  const int64_t id = db_.lastInsertRowId();
  PM_TRY(auditInTx("station.add", "station " + std::to_string(id),
                   nlohmann::json{{"name", r.name}, {"description", r.description}}.dump()));
  PM_TRY(tx->commit());
  return id;
}

Expected<std::vector<StationRecord>> Store::listStations() {
  auto st = db_.prepare("SELECT id, name, description, created_at FROM stations ORDER BY id");
  if (!st) return st.error();
  std::vector<StationRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back({st->columnInt(0), st->columnText(1), st->columnText(2), st->columnText(3)});
  }
  return out;
}

Expected<int64_t> Store::defaultStationId() {
  auto id = db_.queryInt("SELECT COALESCE(min(id), 0) FROM stations");
  if (!id) return id.error();
  if (*id == 0) return makeError(dbPath() + ": the store has no station");
  return *id;
}

// ------------------------------------------------------------------ calibrations

namespace {
constexpr const char* kCalibCols =
    "SELECT id, station_id, kind, file, metrics_json, active, created_by, created_at FROM calibrations";

CalibrationRecord readCalibration(const Statement& st) {
  return {st.columnInt(0), st.columnInt(1), st.columnText(2), st.columnText(3),
          st.columnText(4), st.columnInt(5) != 0, st.columnText(6), st.columnText(7)};
}
}  // namespace

Expected<int64_t> Store::addCalibration(const CalibrationRecord& c) {
  if (c.kind.empty()) return makeError("calibration: empty kind");
  if (c.file.empty()) return makeError("calibration of kind '" + c.kind + "': empty file name");
  PM_TRY(validJson(c.metrics_json, "calibration '" + c.file + "' metrics"));
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  int64_t station = c.station_id;
  if (station == 0) {
    auto d = defaultStationId();
    if (!d) return d.error();
    station = *d;
  }
  if (c.active) {
    auto off = db_.prepare("UPDATE calibrations SET active = 0 WHERE active = 1 AND kind = ?");
    if (!off) return off.error();
    PM_TRY(off->bind(1, c.kind).run());
  }
  auto st = db_.prepare(std::string("INSERT INTO calibrations(station_id, kind, file, metrics_json, active, "
                                    "created_by, created_at) VALUES(?, ?, ?, ?, ?, ?, COALESCE(NULLIF(?, ''), ") +
                        kNow + "))");
  if (!st) return st.error();
  PM_TRY(st->bind(1, station).bind(2, c.kind).bind(3, c.file).bind(4, c.metrics_json)
             .bind(5, int64_t(c.active ? 1 : 0)).bind(6, c.created_by.empty() ? user_ : c.created_by)
             .bind(7, c.created_at).run());
  const int64_t id = db_.lastInsertRowId();
  PM_TRY(auditInTx("calibration.add", "calibration " + std::to_string(id),
                   nlohmann::json{{"kind", c.kind}, {"file", c.file}, {"active", c.active},
                                  {"station_id", station}}.dump()));
  PM_TRY(tx->commit());
  return id;
}

Status Store::setActiveCalibration(const std::string& kind, int64_t id) {
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  auto check = db_.prepare("SELECT kind FROM calibrations WHERE id = ?");
  if (!check) return check.error();
  check->bind(1, id);
  auto row = check->step();
  if (!row) return row.error();
  if (!*row) return makeError(dbPath() + ": no calibration with id " + std::to_string(id));
  if (check->columnText(0) != kind)
    return makeError(dbPath() + ": calibration " + std::to_string(id) + " is of kind '" + check->columnText(0) +
                     "', not '" + kind + "'");
  check->reset();
  auto prev = db_.prepare("SELECT id FROM calibrations WHERE active = 1 AND kind = ?");
  if (!prev) return prev.error();
  prev->bind(1, kind);
  auto prow = prev->step();
  if (!prow) return prow.error();
  // -1 = none was active (a plain integer: GCC 12 misreads optional<int64_t> in json below).
  const int64_t previous = *prow ? prev->columnInt(0) : -1;
  prev->reset();
  auto off = db_.prepare("UPDATE calibrations SET active = 0 WHERE active = 1 AND kind = ?");
  if (!off) return off.error();
  PM_TRY(off->bind(1, kind).run());
  auto on = db_.prepare("UPDATE calibrations SET active = 1 WHERE id = ?");
  if (!on) return on.error();
  PM_TRY(on->bind(1, id).run());
  nlohmann::json d{{"kind", kind}, {"previous", previous >= 0 ? nlohmann::json(previous) : nlohmann::json()}};
  PM_TRY(auditInTx("calibration.activate", "calibration " + std::to_string(id), d.dump()));
  return tx->commit();
}

Expected<std::optional<CalibrationRecord>> Store::activeCalibration(const std::string& kind) {
  auto st = db_.prepare(std::string(kCalibCols) + " WHERE active = 1 AND kind = ?");
  if (!st) return st.error();
  st->bind(1, kind);
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return std::optional<CalibrationRecord>();
  return std::optional<CalibrationRecord>(readCalibration(*st));
}

Expected<CalibrationRecord> Store::calibration(int64_t id) {
  auto st = db_.prepare(std::string(kCalibCols) + " WHERE id = ?");
  if (!st) return st.error();
  st->bind(1, id);
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return makeError(dbPath() + ": no calibration with id " + std::to_string(id));
  return readCalibration(*st);
}

Expected<std::vector<CalibrationRecord>> Store::listCalibrations() {
  auto st = db_.prepare(std::string(kCalibCols) + " ORDER BY id");
  if (!st) return st.error();
  std::vector<CalibrationRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back(readCalibration(*st));
  }
  return out;
}

// ------------------------------------------------------------------ panel types

namespace {
constexpr const char* kPanelCols =
    "SELECT id, name, init_folder, mf_count, options_json, created_at, updated_at FROM panel_types";

PanelTypeRecord readPanelType(const Statement& st) {
  return {st.columnInt(0), st.columnText(1), st.columnText(2), static_cast<int>(st.columnInt(3)),
          st.columnText(4), st.columnText(5), st.columnText(6)};
}
}  // namespace

Expected<int64_t> Store::upsertPanelType(const PanelTypeRecord& p) {
  if (p.name.empty()) return makeError("panel type: empty name");
  if (p.mf_count < 0) return makeError("panel type '" + p.name + "': negative MF count");
  PM_TRY(validJson(p.options_json, "panel type '" + p.name + "' options"));
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  auto st = db_.prepare(std::string("INSERT INTO panel_types(name, init_folder, mf_count, options_json, created_at, "
                                    "updated_at) VALUES(?1, ?2, ?3, ?4, COALESCE(NULLIF(?5, ''), ") + kNow + "), " +
                        kNow + ") ON CONFLICT(name) DO UPDATE SET init_folder = excluded.init_folder, "
                        "mf_count = excluded.mf_count, options_json = excluded.options_json, "
                        "updated_at = excluded.updated_at RETURNING id");
  if (!st) return st.error();
  st->bind(1, p.name).bind(2, p.init_folder).bind(3, int64_t(p.mf_count)).bind(4, p.options_json)
      .bind(5, p.created_at);
  auto row = st->step();
  if (!row) return row.error();
  const int64_t id = st->columnInt(0);
  st->reset();
  PM_TRY(auditInTx("panel_type.upsert", "panel_type " + p.name,
                   nlohmann::json{{"id", id}, {"init_folder", p.init_folder}, {"mf_count", p.mf_count},
                                  {"options", nlohmann::json::parse(p.options_json)}}.dump()));
  PM_TRY(tx->commit());
  return id;
}

Expected<std::optional<PanelTypeRecord>> Store::panelType(const std::string& name) {
  auto st = db_.prepare(std::string(kPanelCols) + " WHERE name = ?");
  if (!st) return st.error();
  st->bind(1, name);
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return std::optional<PanelTypeRecord>();
  return std::optional<PanelTypeRecord>(readPanelType(*st));
}

Expected<PanelTypeRecord> Store::panelType(int64_t id) {
  auto st = db_.prepare(std::string(kPanelCols) + " WHERE id = ?");
  if (!st) return st.error();
  st->bind(1, id);
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return makeError(dbPath() + ": no panel type with id " + std::to_string(id));
  return readPanelType(*st);
}

Expected<std::vector<PanelTypeRecord>> Store::listPanelTypes() {
  auto st = db_.prepare(std::string(kPanelCols) + " ORDER BY name");
  if (!st) return st.error();
  std::vector<PanelTypeRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back(readPanelType(*st));
  }
  return out;
}

// ------------------------------------------------------------------ runs

Expected<int64_t> Store::beginRun(const RunRecord& r) {
  PM_TRY(validJson(r.summary_json, "run summary"));
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  auto st = db_.prepare(std::string("INSERT INTO runs(panel_type_id, source_dataset, started_at, ended_at, status, "
                                    "summary_json) VALUES(?, ?, COALESCE(NULLIF(?, ''), ") + kNow +
                        "), NULLIF(?, ''), ?, ?)");
  if (!st) return st.error();
  PM_TRY(st->bind(1, r.panel_type_id).bind(2, r.source_dataset).bind(3, r.started_at).bind(4, r.ended_at)
             .bind(5, r.status).bind(6, r.summary_json).run());
  const int64_t id = db_.lastInsertRowId();
  auto link = db_.prepare("INSERT INTO run_calibrations(run_id, calibration_id) VALUES(?, ?)");
  if (!link) return link.error();
  for (int64_t c : std::set<int64_t>(r.calibration_ids.begin(), r.calibration_ids.end())) {
    link->reset();
    PM_TRY(link->bind(1, id).bind(2, c).run());
  }
  PM_TRY(tx->commit());
  return id;
}

Status Store::finishRun(int64_t run_id, const std::string& status, const std::string& summary_json) {
  PM_TRY(validJson(summary_json, "run " + std::to_string(run_id) + " summary"));
  auto st = db_.prepare(std::string("UPDATE runs SET status = ?, summary_json = ?, ended_at = ") + kNow +
                        " WHERE id = ?");
  if (!st) return st.error();
  PM_TRY(st->bind(1, status).bind(2, summary_json).bind(3, run_id).run());
  if (db_.changes() == 0) return makeError(dbPath() + ": no run with id " + std::to_string(run_id));
  return {};
}

namespace {
constexpr const char* kRunCols =
    "SELECT r.id, r.panel_type_id, r.source_dataset, r.started_at, COALESCE(r.ended_at, ''), r.status, "
    "r.summary_json, (SELECT group_concat(calibration_id) FROM run_calibrations c WHERE c.run_id = r.id) "
    "FROM runs r";

RunRecord readRun(const Statement& st) {
  RunRecord r;
  r.id = st.columnInt(0);
  r.panel_type_id = st.columnInt(1);
  r.source_dataset = st.columnText(2);
  r.started_at = st.columnText(3);
  r.ended_at = st.columnText(4);
  r.status = st.columnText(5);
  r.summary_json = st.columnText(6);
  const std::string ids = st.columnText(7);
  for (size_t p = 0; p < ids.size();) {
    size_t q = ids.find(',', p);
    if (q == std::string::npos) q = ids.size();
    r.calibration_ids.push_back(std::stoll(ids.substr(p, q - p)));
    p = q + 1;
  }
  return r;
}
}  // namespace

Expected<RunRecord> Store::run(int64_t run_id) {
  auto st = db_.prepare(std::string(kRunCols) + " WHERE r.id = ?");
  if (!st) return st.error();
  st->bind(1, run_id);
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return makeError(dbPath() + ": no run with id " + std::to_string(run_id));
  return readRun(*st);
}

Expected<std::vector<RunRecord>> Store::listRuns(const RunQuery& q) {
  auto st = db_.prepare(std::string(kRunCols) + " WHERE (?1 IS NULL OR r.panel_type_id = ?1) "
                        "ORDER BY r.started_at DESC, r.id DESC LIMIT ?2");
  if (!st) return st.error();
  st->bind(1, q.panel_type_id).bind(2, q.limit);
  std::vector<RunRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back(readRun(*st));
  }
  return out;
}

// ------------------------------------------------------------------ frames and events

Status Store::appendFrames(const std::vector<FrameRecord>& frames, const std::vector<EventRecord>& events) {
  if (frames.empty() && events.empty()) return {};
  for (const auto& f : frames) {
    const std::string where = "run " + std::to_string(f.run_id) + " frame " + std::to_string(f.index);
    if (f.mf_left.size() % 2 || f.mf_right.size() % 2 || f.mf_3d.size() % 3)
      return makeError(where + ": MF arrays must hold xy pairs (2D) and xyz triples (3D)");
  }
  auto tx = Transaction::begin(db_);
  if (!tx) return tx.error();
  auto fst = db_.cached("INSERT INTO frames(run_id, frame_index, t, state, mf_left, mf_right, mf_3d, motion, pose) "
                        "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!fst) return fst.error();
  Statement& s = **fst;
  for (const auto& f : frames) {
    s.reset();
    s.bind(1, f.run_id).bind(2, f.index).bind(3, f.t).bind(4, f.state).bindDoubles(5, f.mf_left)
        .bindDoubles(6, f.mf_right).bindDoubles(7, f.mf_3d).bindDoubles(8, f.motion.data(), 12)
        .bindDoubles(9, f.pose.data(), 12);
    if (auto r = s.run(); !r)
      return makeError("run " + std::to_string(f.run_id) + " frame " + std::to_string(f.index) + ": " + r.message());
  }
  auto est = db_.cached("INSERT INTO events(run_id, frame_index, kind, view, mf, detail) VALUES(?, ?, ?, ?, ?, ?)");
  if (!est) return est.error();
  Statement& e = **est;
  for (const auto& ev : events) {
    e.reset();
    e.bind(1, ev.run_id).bind(2, ev.frame_index).bind(3, ev.kind).bind(4, ev.view).bind(5, ev.mf).bind(6, ev.detail);
    if (auto r = e.run(); !r) return makeError("run " + std::to_string(ev.run_id) + " event: " + r.message());
  }
  return tx->commit();
}

Expected<std::vector<FrameRecord>> Store::frames(int64_t run_id) {
  auto st = db_.prepare("SELECT frame_index, t, state, mf_left, mf_right, mf_3d, motion, pose FROM frames "
                        "WHERE run_id = ? ORDER BY frame_index");
  if (!st) return st.error();
  st->bind(1, run_id);
  std::vector<FrameRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    FrameRecord f;
    f.run_id = run_id;
    f.index = st->columnInt(0);
    f.t = st->columnDouble(1);
    f.state = st->columnText(2);
    const std::string where = dbPath() + ": run " + std::to_string(run_id) + " frame " + std::to_string(f.index);
    PM_TRY_ASSIGN(l, st->columnDoubles(3));
    PM_TRY_ASSIGN(r, st->columnDoubles(4));
    PM_TRY_ASSIGN(x, st->columnDoubles(5));
    PM_TRY_ASSIGN(m, fixedDoubles<12>(*st, 6, where + " motion"));
    PM_TRY_ASSIGN(p, fixedDoubles<12>(*st, 7, where + " pose"));
    f.mf_left = std::move(l);
    f.mf_right = std::move(r);
    f.mf_3d = std::move(x);
    f.motion = m;
    f.pose = p;
    out.push_back(std::move(f));
  }
  return out;
}

Expected<int64_t> Store::frameCount(int64_t run_id) {
  auto st = db_.prepare("SELECT count(*) FROM frames WHERE run_id = ?");
  if (!st) return st.error();
  st->bind(1, run_id);
  auto row = st->step();
  if (!row) return row.error();
  return st->columnInt(0);
}

Expected<std::vector<EventRecord>> Store::events(int64_t run_id) {
  auto st = db_.prepare("SELECT id, frame_index, kind, view, mf, detail FROM events WHERE run_id = ? ORDER BY id");
  if (!st) return st.error();
  st->bind(1, run_id);
  std::vector<EventRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back({st->columnInt(0), run_id, st->columnOptionalInt(1), st->columnText(2), st->columnText(3),
                   st->columnOptionalInt(4), st->columnText(5)});
  }
  return out;
}

// ------------------------------------------------------------------ defects and marks

Expected<int64_t> Store::addDefect(const DefectRecord& d) {
  if (d.points.size() % 3 || d.triangles.size() % 3)
    return makeError("defect '" + d.label + "': points must be xyz triples and triangles index triples");
  const int64_t n = static_cast<int64_t>(d.points.size() / 3);
  for (int32_t i : d.triangles)
    if (i < 0 || i >= n)
      return makeError("defect '" + d.label + "': triangle index " + std::to_string(i) + " outside 0.." +
                       std::to_string(n - 1));
  auto st = db_.prepare("INSERT INTO defects(run_id, label, points, contact, normal, triangles) VALUES(?, ?, ?, ?, ?, ?)");
  if (!st) return st.error();
  PM_TRY(st->bind(1, d.run_id).bind(2, d.label).bindDoubles(3, d.points).bindDoubles(4, d.contact.data(), 3)
             .bindDoubles(5, d.normal.data(), 3)
             .bindBlob(6, d.triangles.data(), d.triangles.size() * sizeof(int32_t)).run());
  return db_.lastInsertRowId();
}

Expected<std::vector<DefectRecord>> Store::defects(int64_t run_id) {
  auto st = db_.prepare("SELECT id, label, points, contact, normal, triangles FROM defects WHERE run_id = ? ORDER BY id");
  if (!st) return st.error();
  st->bind(1, run_id);
  std::vector<DefectRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    DefectRecord d;
    d.id = st->columnInt(0);
    d.run_id = run_id;
    d.label = st->columnText(1);
    const std::string where = dbPath() + ": defect " + std::to_string(d.id);
    PM_TRY_ASSIGN(pts, st->columnDoubles(2));
    PM_TRY_ASSIGN(c, fixedDoubles<3>(*st, 3, where + " contact"));
    PM_TRY_ASSIGN(nrm, fixedDoubles<3>(*st, 4, where + " normal"));
    d.points = std::move(pts);
    d.contact = c;
    d.normal = nrm;
    const auto tri = st->columnBlob(5);
    d.triangles.resize(tri.size() / sizeof(int32_t));
    if (!tri.empty()) std::memcpy(d.triangles.data(), tri.data(), d.triangles.size() * sizeof(int32_t));
    out.push_back(std::move(d));
  }
  return out;
}

Expected<int64_t> Store::addMark(const MarkRecord& m) {
  auto st = db_.prepare("INSERT INTO marks(run_id, defect_id, t, target, tcp_pose, error_m) VALUES(?, ?, ?, ?, ?, ?)");
  if (!st) return st.error();
  PM_TRY(st->bind(1, m.run_id).bind(2, m.defect_id).bind(3, m.t).bindDoubles(4, m.target.data(), 3)
             .bindDoubles(5, m.tcp_pose.data(), 12).bind(6, m.error_m).run());
  return db_.lastInsertRowId();
}

Expected<std::vector<MarkRecord>> Store::marks(int64_t run_id) {
  auto st = db_.prepare("SELECT id, defect_id, t, target, tcp_pose, error_m FROM marks WHERE run_id = ? ORDER BY id");
  if (!st) return st.error();
  st->bind(1, run_id);
  std::vector<MarkRecord> out;
  for (;;) {
    auto row = st->step();
    if (!row) return row.error();
    if (!*row) break;
    MarkRecord m;
    m.id = st->columnInt(0);
    m.run_id = run_id;
    m.defect_id = st->columnOptionalInt(1);
    m.t = st->columnDouble(2);
    const std::string where = dbPath() + ": mark " + std::to_string(m.id);
    PM_TRY_ASSIGN(tg, fixedDoubles<3>(*st, 3, where + " target"));
    PM_TRY_ASSIGN(tcp, fixedDoubles<12>(*st, 4, where + " tcp_pose"));
    m.target = tg;
    m.tcp_pose = tcp;
    m.error_m = st->columnOptionalDouble(5);
    out.push_back(m);
  }
  return out;
}

// ------------------------------------------------------------------ check

Expected<std::vector<std::string>> Store::check() {
  std::vector<std::string> problems;
  {
    auto st = db_.prepare("PRAGMA integrity_check");
    if (!st) return st.error();
    for (;;) {
      auto row = st->step();
      if (!row) {
        problems.push_back(row.message());
        break;
      }
      if (!*row) break;
      const std::string line = st->columnText(0);
      if (line != "ok") problems.push_back(dbPath() + ": integrity_check: " + line);
    }
  }
  {
    auto st = db_.prepare("PRAGMA foreign_key_check");
    if (!st) return st.error();
    for (;;) {
      auto row = st->step();
      if (!row) return row.error();
      if (!*row) break;
      problems.push_back(dbPath() + ": table " + st->columnText(0) + " row " + std::to_string(st->columnInt(1)) +
                         " refers to a missing row of " + st->columnText(2));
    }
  }
  std::error_code ec;
  auto cals = listCalibrations();
  if (!cals) return cals.error();
  for (const auto& c : *cals)
    if (!fs::is_regular_file(resolve(c.file), ec))
      problems.push_back("calibration " + std::to_string(c.id) + " (" + c.kind + "): file " + resolve(c.file) +
                         " does not exist");
  auto pts = listPanelTypes();
  if (!pts) return pts.error();
  for (const auto& p : *pts)
    if (!fs::is_directory(resolve(p.init_folder), ec))
      problems.push_back("panel type '" + p.name + "': initialization folder " + resolve(p.init_folder) +
                         " does not exist");
  return problems;
}

}  // namespace pm::db
