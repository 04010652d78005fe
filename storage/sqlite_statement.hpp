#pragma once
// A prepared SQLite statement that finalizes itself, a column read as text, and the error of
// a failed call: what every table of standd.db (the session index, the lab outbox) binds,
// reads and reports through.

#include <sqlite3.h>

#include <cstdint>
#include <string>

#include "common/result.hpp"

namespace calstand::daemon {

// "standd.db: WHAT: SQLite's message for the last call on db".
inline Error sql_error(sqlite3* db, const std::string& what) {
  return Error{"standd.db: " + what + ": " + sqlite3_errmsg(db)};
}

class SqliteStatement {
 public:
  // get() is null when the SQL did not prepare (the caller reports sqlite3_errmsg).
  SqliteStatement(sqlite3* db, const char* sql) {
    sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~SqliteStatement() { sqlite3_finalize(stmt_); }
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  void bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void bind(int i, int v) { sqlite3_bind_int(stmt_, i, v); }
  void bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

// A text column, "" for NULL.
inline std::string column_text(sqlite3_stmt* s, int col) {
  const auto* p = sqlite3_column_text(s, col);
  return p ? reinterpret_cast<const char*>(p) : "";
}

}  // namespace calstand::daemon
