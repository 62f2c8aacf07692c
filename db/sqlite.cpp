#include "db/sqlite.h"

#include <sqlite3.h>

#include <cstdio>
#include <cstring>

namespace pm::db {

// ---------------------------------------------------------------- Statement

Statement::Statement(Statement&& o) noexcept
    : db_(o.db_), stmt_(o.stmt_), sql_(std::move(o.sql_)), bind_error_(std::move(o.bind_error_)) {
  o.stmt_ = nullptr;
}

Statement& Statement::operator=(Statement&& o) noexcept {
  if (this != &o) {
    if (stmt_) sqlite3_finalize(stmt_);
    db_ = o.db_;
    stmt_ = o.stmt_;
    sql_ = std::move(o.sql_);
    bind_error_ = std::move(o.bind_error_);
    o.stmt_ = nullptr;
  }
  return *this;
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Statement& Statement::checkBind(int rc, int index) {
  if (rc != SQLITE_OK && !bind_error_)
    bind_error_ = db_->error("binding parameter " + std::to_string(index), sql_);
  return *this;
}

Statement& Statement::bind(int index, int64_t v) {
  return checkBind(sqlite3_bind_int64(stmt_, index, v), index);
}
Statement& Statement::bind(int index, double v) {
  return checkBind(sqlite3_bind_double(stmt_, index, v), index);
}
Statement& Statement::bind(int index, std::string_view text) {
  return checkBind(sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT,
                                       SQLITE_UTF8),
                   index);
}
Statement& Statement::bindNull(int index) { return checkBind(sqlite3_bind_null(stmt_, index), index); }
Statement& Statement::bind(int index, std::optional<int64_t> v) {
  return v ? bind(index, *v) : bindNull(index);
}
Statement& Statement::bind(int index, std::optional<double> v) {
  return v ? bind(index, *v) : bindNull(index);
}
Statement& Statement::bindDoubles(int index, const double* data, size_t n) {
  static_assert(sizeof(double) == 8, "float64 BLOBs need 8-byte doubles");
  return bindBlob(index, data, n * sizeof(double));
}
Statement& Statement::bindBlob(int index, const void* data, size_t bytes) {
  // A zero-length BLOB, not NULL, so that "no MFs" and "unknown" stay distinct.
  static const char kEmpty = 0;
  return checkBind(sqlite3_bind_blob64(stmt_, index, bytes ? data : &kEmpty, bytes, SQLITE_TRANSIENT),
                   index);
}

Expected<bool> Statement::step() {
  if (bind_error_) {
    Error e = *bind_error_;
    return e;
  }
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Error e = db_->error("executing", sql_);
  sqlite3_reset(stmt_);  // release locks held by the failed statement
  return e;
}

Status Statement::run() {
  for (;;) {
    auto r = step();
    if (!r) return r.error();
    if (!*r) break;
  }
  sqlite3_reset(stmt_);
  return {};
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_.reset();
}

bool Statement::isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
int64_t Statement::columnInt(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::columnDouble(int col) const { return sqlite3_column_double(stmt_, col); }
std::string Statement::columnText(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
}
std::optional<int64_t> Statement::columnOptionalInt(int col) const {
  if (isNull(col)) return std::nullopt;
  return columnInt(col);
}
std::optional<double> Statement::columnOptionalDouble(int col) const {
  if (isNull(col)) return std::nullopt;
  return columnDouble(col);
}
std::vector<unsigned char> Statement::columnBlob(int col) const {
  const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  return p ? std::vector<unsigned char>(p, p + n) : std::vector<unsigned char>();
}
Expected<std::vector<double>> Statement::columnDoubles(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const size_t n = static_cast<size_t>(sqlite3_column_bytes(stmt_, col));
  if (n % sizeof(double) != 0)
    return makeError(db_->path() + ": column '" + std::string(sqlite3_column_name(stmt_, col)) +
                     "' holds " + std::to_string(n) + " bytes, not a whole number of float64 values");
  std::vector<double> v(n / sizeof(double));
  if (n) std::memcpy(v.data(), p, n);
  return v;
}

// ---------------------------------------------------------------- Database

Database::Database(Database&& o) noexcept
    : db_(o.db_), path_(std::move(o.path_)), cache_(std::move(o.cache_)) {
  o.db_ = nullptr;
  // Cached statements keep a pointer to their Database for error messages.
  for (auto& [sql, st] : cache_) st->db_ = this;
}

Database& Database::operator=(Database&& o) noexcept {
  if (this != &o) {
    cache_.clear();
    if (db_) sqlite3_close_v2(db_);
    db_ = o.db_;
    path_ = std::move(o.path_);
    cache_ = std::move(o.cache_);
    o.db_ = nullptr;
    for (auto& [sql, st] : cache_) st->db_ = this;
  }
  return *this;
}

Database::~Database() {
  cache_.clear();  // statements first, then the connection
  if (db_) sqlite3_close_v2(db_);
}

Expected<Database> Database::open(const std::string& path, OpenFlags flags) {
  int f = SQLITE_OPEN_NOMUTEX;  // one connection per thread
  switch (flags) {
    case OpenFlags::ReadOnly: f |= SQLITE_OPEN_READONLY; break;
    case OpenFlags::ReadWrite: f |= SQLITE_OPEN_READWRITE; break;
    case OpenFlags::ReadWriteCreate: f |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE; break;
    case OpenFlags::ReadOnlyImmutable: f |= SQLITE_OPEN_READONLY | SQLITE_OPEN_URI; break;
  }
  std::string name = path;
  if (flags == OpenFlags::ReadOnlyImmutable) {
    name = "file:";
    for (char c : path) {
      if (c == '%' || c == '?' || c == '#') {
        char hex[4];
        std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(c));
        name += hex;
      } else {
        name += c;
      }
    }
    name += "?immutable=1";
  }
  Database d;
  d.path_ = path;
  const int rc = sqlite3_open_v2(name.c_str(), &d.db_, f, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = d.db_ ? sqlite3_errmsg(d.db_) : sqlite3_errstr(rc);
    return makeError(path + ": cannot open the database: " + msg);
  }
  sqlite3_extended_result_codes(d.db_, 1);
  return d;
}

Status Database::exec(std::string_view sql) {
  const std::string s(sql);
  if (sqlite3_exec(db_, s.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return error("executing", s);
  return {};
}

Expected<Statement> Database::prepare(std::string_view sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &st, nullptr) != SQLITE_OK)
    return error("preparing", sql);
  return Statement(this, st, std::string(sql));
}

Expected<Statement*> Database::cached(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                           &st, nullptr) != SQLITE_OK)
      return error("preparing", sql);
    it = cache_.emplace(sql, std::unique_ptr<Statement>(new Statement(this, st, sql))).first;
  }
  it->second->reset();
  return it->second.get();
}

Expected<int64_t> Database::queryInt(std::string_view sql) {
  auto st = prepare(sql);
  if (!st) return st.error();
  auto row = st->step();
  if (!row) return row.error();
  if (!*row) return makeError(path_ + ": query returned no row [SQL: " + std::string(sql) + "]");
  return st->columnInt(0);
}

int64_t Database::lastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
int Database::changes() const { return sqlite3_changes(db_); }
bool Database::readOnly() const { return sqlite3_db_readonly(db_, "main") == 1; }
bool Database::inTransaction() const { return sqlite3_get_autocommit(db_) == 0; }
int Database::lastErrorCode() const { return db_ ? sqlite3_extended_errcode(db_) : SQLITE_MISUSE; }

Error Database::error(std::string_view what, std::string_view sql) const {
  std::string msg = path_ + ": " + std::string(what) + " failed: ";
  if (!db_) return makeError(msg + "no connection");
  msg += sqlite3_errmsg(db_);
  const int code = sqlite3_extended_errcode(db_);
  // Name the shop-floor causes in words an engineer acts on.
  switch (code & 0xff) {
    case SQLITE_FULL: msg += " (the disk holding the store is full)"; break;
    case SQLITE_READONLY: msg += " (the store is read-only: check the folder's permissions/mount)"; break;
    case SQLITE_CORRUPT: msg += " (the database file is damaged: restore it from a backup)"; break;
    case SQLITE_NOTADB: msg += " (this file is not an SQLite database)"; break;
    case SQLITE_BUSY: msg += " (another program held the store's lock longer than the busy timeout)"; break;
    case SQLITE_IOERR: msg += " (I/O error: check the disk)"; break;
    default: break;
  }
  if (!sql.empty()) msg += " [SQL: " + std::string(sql.substr(0, 200)) + "]";
  return makeError(std::move(msg));
}

// ---------------------------------------------------------------- Transaction

Expected<Transaction> Transaction::begin(Database& db) {
  const bool nested = db.inTransaction();
  if (auto s = db.exec(nested ? "SAVEPOINT pm_nested" : "BEGIN IMMEDIATE"); !s) return s.error();
  return Transaction(&db, nested);
}

Transaction::Transaction(Transaction&& o) noexcept : db_(o.db_), nested_(o.nested_) { o.db_ = nullptr; }

Transaction::~Transaction() { rollback(); }

Status Transaction::commit() {
  if (!db_) return makeError("transaction already finished");
  Database* db = db_;
  if (auto s = db->exec(nested_ ? "RELEASE pm_nested" : "COMMIT"); !s) {
    rollback();
    return s;
  }
  db_ = nullptr;
  return {};
}

void Transaction::rollback() {
  if (!db_) return;
  // After some errors (SQLITE_FULL, IOERR) SQLite has already rolled back the whole
  // transaction; then there is nothing left to undo.
  if (db_->inTransaction())
    sqlite3_exec(db_->handle(), nested_ ? "ROLLBACK TO pm_nested; RELEASE pm_nested" : "ROLLBACK", nullptr,
                 nullptr, nullptr);
  db_ = nullptr;
}

}  // namespace pm::db
