#pragma once
// A thin RAII layer over the SQLite C API: one Database per connection, prepared Statements
// with typed binds, and Transactions that roll back unless committed. Every error is a value
// whose message names the database file, the SQL and SQLite's own explanation.
// Not thread-safe: one connection per thread (the RunRecorder opens its own).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/expected.h"

struct sqlite3;
struct sqlite3_stmt;

namespace pm::db {

class Database;

class Statement {
 public:
  Statement() = default;
  Statement(Statement&&) noexcept;
  Statement& operator=(Statement&&) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Binds are 1-based like SQLite's; a failing bind is remembered and reported by step()/run().
  Statement& bind(int index, int64_t v);
  Statement& bind(int index, int v) { return bind(index, static_cast<int64_t>(v)); }
  Statement& bind(int index, double v);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) { return bind(index, std::string_view(text)); }
  Statement& bindNull(int index);
  Statement& bind(int index, std::optional<int64_t> v);
  Statement& bind(int index, std::optional<double> v);
  // Doubles as a BLOB of native little-endian float64 values (see docs/store.md).
  Statement& bindDoubles(int index, const double* data, size_t n);
  Statement& bindDoubles(int index, const std::vector<double>& v) {
    return bindDoubles(index, v.data(), v.size());
  }
  Statement& bindBlob(int index, const void* data, size_t bytes);

  // One step: true when a row is available, false when the statement is done.
  Expected<bool> step();
  // Steps to completion, for statements that return no rows.
  Status run();
  // Ready for new binds (clears the old ones).
  void reset();

  bool isNull(int col) const;
  int64_t columnInt(int col) const;
  double columnDouble(int col) const;
  std::string columnText(int col) const;
  std::optional<int64_t> columnOptionalInt(int col) const;
  std::optional<double> columnOptionalDouble(int col) const;
  // A float64 BLOB column; an error when the byte count is not a multiple of 8.
  Expected<std::vector<double>> columnDoubles(int col) const;
  std::vector<unsigned char> columnBlob(int col) const;

  const std::string& sql() const { return sql_; }

 private:
  friend class Database;
  Statement(Database* db, sqlite3_stmt* stmt, std::string sql)
      : db_(db), stmt_(stmt), sql_(std::move(sql)) {}
  Statement& checkBind(int rc, int index);

  Database* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  std::optional<Error> bind_error_;
};

enum class OpenFlags {
  ReadOnly,
  ReadWrite,
  ReadWriteCreate,
  // Read-only media (e.g. a read-only mount): SQLite cannot create the WAL's -shm file there,
  // and since nobody can write the file either, it may be read without locks ("immutable").
  ReadOnlyImmutable,
};

class Database {
 public:
  Database() = default;
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  static Expected<Database> open(const std::string& path, OpenFlags flags);

  // Runs one or more SQL statements that return no rows.
  Status exec(std::string_view sql);
  Expected<Statement> prepare(std::string_view sql);
  // A statement prepared once and kept for the connection's life; it comes back reset.
  Expected<Statement*> cached(const std::string& sql);
  // The single integer a query like "PRAGMA user_version" returns.
  Expected<int64_t> queryInt(std::string_view sql);

  int64_t lastInsertRowId() const;
  int changes() const;
  bool readOnly() const;
  bool inTransaction() const;
  const std::string& path() const { return path_; }
  sqlite3* handle() { return db_; }

  // "<file>: <what>: <sqlite message> [SQL: ...]" built from the connection's last error.
  Error error(std::string_view what, std::string_view sql = {}) const;
  // The extended result code of the last failure (SQLITE_FULL, SQLITE_CORRUPT, ...).
  int lastErrorCode() const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::map<std::string, std::unique_ptr<Statement>> cache_;
};

// BEGIN IMMEDIATE ... COMMIT. Immediate so that a writer takes the write lock up front and the
// busy timeout applies (a deferred read-then-write transaction in WAL mode fails with
// SQLITE_BUSY_SNAPSHOT without waiting). Destroying an uncommitted Transaction rolls it back.
// Begun inside another transaction it is a SAVEPOINT, so that store calls compose into one
// atomic change.
class Transaction {
 public:
  static Expected<Transaction> begin(Database& db);
  Transaction(Transaction&&) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  ~Transaction();
  Status commit();
  void rollback();

 private:
  Transaction(Database* db, bool nested) : db_(db), nested_(nested) {}
  Database* db_ = nullptr;
  bool nested_ = false;
};

}  // namespace pm::db
