#include "storage/outbox.hpp"

#include "storage/sqlite_statement.hpp"

namespace calstand::daemon {

namespace {

Error outbox_sql_error(sqlite3* db, const std::string& what) {
  return sql_error(db, "lab outbox: " + what);
}

// AUTOINCREMENT: a sequence number is never reused, so a sender's remove(seq) of a message
// that was replaced meanwhile can never hit the replacement.
constexpr const char* kTable = R"sql(
CREATE TABLE IF NOT EXISTS lab_outbox (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  session_id TEXT NOT NULL UNIQUE,
  payload TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  last_error TEXT NOT NULL DEFAULT ''
);
)sql";

}  // namespace

namespace outbox {

Result<void> create_table(sqlite3* db) {
  char* msg = nullptr;
  if (sqlite3_exec(db, kTable, nullptr, nullptr, &msg) != SQLITE_OK) {
    Error e{"standd.db: lab outbox: " + std::string(msg ? msg : "error")};
    sqlite3_free(msg);
    return e;
  }
  return success();
}

Result<void> put(sqlite3* db, const std::string& session_id, const std::string& payload) {
  // REPLACE deletes the waiting copy and inserts the new one with the next seq.
  SqliteStatement st(db, "INSERT OR REPLACE INTO lab_outbox (session_id, payload) VALUES (?, ?);");
  if (!st.get()) return outbox_sql_error(db, "prepare put");
  st.bind(1, session_id);
  st.bind(2, payload);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return outbox_sql_error(db, "put " + session_id);
  return success();
}

Result<int64_t> depth(sqlite3* db) {
  SqliteStatement st(db, "SELECT COUNT(*) FROM lab_outbox;");
  if (!st.get()) return outbox_sql_error(db, "prepare depth");
  if (sqlite3_step(st.get()) != SQLITE_ROW) return outbox_sql_error(db, "depth");
  return static_cast<int64_t>(sqlite3_column_int64(st.get(), 0));
}

}  // namespace outbox

Result<Outbox> Outbox::open(const std::string& path) {
  sqlite3* db = nullptr;
  // No CREATE: SessionStore::open made the file and the table; a missing file is an error.
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    Error e = outbox_sql_error(db, "open " + path);
    sqlite3_close(db);
    return e;
  }
  Outbox box(db);
  // The io thread's transactions are short; waiting for one is better than a failed round.
  sqlite3_busy_timeout(db, 5000);
  char* msg = nullptr;
  if (sqlite3_exec(db, "PRAGMA synchronous=FULL;", nullptr, nullptr, &msg) != SQLITE_OK) {
    Error e{"standd.db: " + std::string(msg ? msg : "error")};
    sqlite3_free(msg);
    return e;
  }
  if (auto ok = outbox::create_table(db); !ok) return ok.error();
  return box;
}

Outbox::~Outbox() {
  if (db_) sqlite3_close(db_);
}

Result<std::optional<OutboxMessage>> Outbox::oldest() {
  SqliteStatement st(db_,
                     "SELECT seq, session_id, payload, attempts, last_error FROM lab_outbox "
                     "ORDER BY attempts >= ?, seq LIMIT 1;");
  st.bind(1, int64_t{kAttemptsBeforeLast});
  if (!st.get()) return outbox_sql_error(db_, "prepare oldest");
  const int rc = sqlite3_step(st.get());
  if (rc == SQLITE_DONE) return std::optional<OutboxMessage>();
  if (rc != SQLITE_ROW) return outbox_sql_error(db_, "oldest");
  OutboxMessage m;
  m.seq = sqlite3_column_int64(st.get(), 0);
  m.session_id = column_text(st.get(), 1);
  m.payload = column_text(st.get(), 2);
  m.attempts = sqlite3_column_int64(st.get(), 3);
  m.last_error = column_text(st.get(), 4);
  return std::optional<OutboxMessage>(std::move(m));
}

Result<void> Outbox::remove(int64_t seq) {
  SqliteStatement st(db_, "DELETE FROM lab_outbox WHERE seq = ?;");
  if (!st.get()) return outbox_sql_error(db_, "prepare remove");
  st.bind(1, seq);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return outbox_sql_error(db_, "remove");
  return success();
}

Result<void> Outbox::note_failure(int64_t seq, const std::string& error) {
  SqliteStatement st(
      db_, "UPDATE lab_outbox SET attempts = attempts + 1, last_error = ? WHERE seq = ?;");
  if (!st.get()) return outbox_sql_error(db_, "prepare note_failure");
  st.bind(1, error);
  st.bind(2, seq);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return outbox_sql_error(db_, "note_failure");
  return success();
}

}  // namespace calstand::daemon
