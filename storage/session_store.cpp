#include "storage/session_store.hpp"

#include <sys/stat.h>

#include <string>
#include <string_view>

#include "storage/outbox.hpp"
#include "storage/sqlite_statement.hpp"

namespace calstand::daemon {

namespace {
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS sessions (
  id TEXT PRIMARY KEY,
  state TEXT NOT NULL,
  step INTEGER NOT NULL,
  steps INTEGER NOT NULL,
  plan_name TEXT NOT NULL,
  dut TEXT NOT NULL,
  label TEXT NOT NULL,
  error TEXT NOT NULL,
  created_utc TEXT NOT NULL,
  started_utc TEXT NOT NULL,
  ended_utc TEXT NOT NULL,
  summary TEXT NOT NULL
);
)sql";

SessionRow row_from(sqlite3_stmt* s) {
  SessionRow r;
  r.id = column_text(s, 0);
  r.state = session_state_from_string(column_text(s, 1)).value_or(SessionState::interrupted);
  r.step = sqlite3_column_int(s, 2);
  r.steps = sqlite3_column_int(s, 3);
  r.plan_name = column_text(s, 4);
  r.dut = column_text(s, 5);
  r.label = column_text(s, 6);
  r.error = column_text(s, 7);
  r.created_utc = column_text(s, 8);
  r.started_utc = column_text(s, 9);
  r.ended_utc = column_text(s, 10);
  r.summary_json = column_text(s, 11);
  return r;
}

constexpr const char* kColumns =
    "id, state, step, steps, plan_name, dut, label, error, created_utc, started_utc, "
    "ended_utc, summary";

// Built by append: GCC 12 warns falsely (-Warray-bounds) on `std::string(…) + kColumns + …`.
std::string select_sql(std::string_view tail) {
  std::string sql = "SELECT ";
  sql.append(kColumns).append(" FROM sessions ").append(tail);
  return sql;
}
}  // namespace

Result<SessionStore> SessionStore::open(const std::string& path) {
  // A database created by an older standd under a looser umask is narrowed to 0640; SQLite
  // gives its WAL and shared-memory files the database's mode.
  for (const std::string& f : {path, path + "-wal", path + "-shm"}) {
    struct stat st {};
    if (::stat(f.c_str(), &st) == 0 && (st.st_mode & 0137) != 0) ::chmod(f.c_str(), 0640);
  }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    Error e = sql_error(db, "open " + path);
    sqlite3_close(db);
    return e;
  }
  SessionStore store(db);
  sqlite3_busy_timeout(db, 2000);
  // WAL + synchronous=FULL: a committed state change survives power loss.
  for (const char* sql : {"PRAGMA journal_mode=WAL;", "PRAGMA synchronous=FULL;", kSchema}) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      Error e{"standd.db: " + std::string(msg ? msg : "error")};
      sqlite3_free(msg);
      return e;
    }
  }
  if (auto ok = outbox::create_table(db); !ok) return ok.error();
  return store;
}

SessionStore::~SessionStore() {
  if (db_) sqlite3_close(db_);
}

Result<void> SessionStore::upsert(const SessionRow& r) {
  SqliteStatement st(
      db_,
      "INSERT INTO sessions (id, state, step, steps, plan_name, dut, label, error, "
      "created_utc, started_utc, ended_utc, summary) VALUES (?,?,?,?,?,?,?,?,?,?,?,?) "
      "ON CONFLICT(id) DO UPDATE SET state=excluded.state, step=excluded.step, "
      "steps=excluded.steps, error=excluded.error, started_utc=excluded.started_utc, "
      "ended_utc=excluded.ended_utc, summary=excluded.summary;");
  if (!st.get()) return sql_error(db_, "prepare upsert");
  st.bind(1, r.id);
  st.bind(2, std::string(to_string(r.state)));
  st.bind(3, r.step);
  st.bind(4, r.steps);
  st.bind(5, r.plan_name);
  st.bind(6, r.dut);
  st.bind(7, r.label);
  st.bind(8, r.error);
  st.bind(9, r.created_utc);
  st.bind(10, r.started_utc);
  st.bind(11, r.ended_utc);
  st.bind(12, r.summary_json);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return sql_error(db_, "upsert " + r.id);
  return success();
}

Result<void> SessionStore::exec(const char* sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &msg) == SQLITE_OK) return success();
  Error e{"standd.db: " + std::string(sql) + ": " + std::string(msg ? msg : "error")};
  sqlite3_free(msg);
  return e;
}

Result<void> SessionStore::upsert(const SessionRow& row, const std::string& lab_message) {
  // IMMEDIATE: the write lock is taken at BEGIN, so a busy database fails here, before any
  // half of the pair is written.
  if (auto ok = exec("BEGIN IMMEDIATE;"); !ok) return ok;
  Result<void> ok = upsert(row);
  if (ok) ok = outbox::put(db_, row.id, lab_message);
  if (ok) ok = exec("COMMIT;");
  if (!ok) (void)exec("ROLLBACK;");
  return ok;
}

Result<int64_t> SessionStore::outbox_depth() const { return outbox::depth(db_); }

Result<void> SessionStore::remove(const std::string& id) {
  SqliteStatement st(db_, "DELETE FROM sessions WHERE id = ?;");
  if (!st.get()) return sql_error(db_, "prepare delete");
  st.bind(1, id);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return sql_error(db_, "delete " + id);
  return success();
}

Result<std::vector<SessionRow>> SessionStore::list() const {
  const std::string sql = select_sql("ORDER BY created_utc, id;");
  SqliteStatement st(db_, sql.c_str());
  if (!st.get()) return sql_error(db_, "prepare list");
  std::vector<SessionRow> out;
  int rc;
  while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) out.push_back(row_from(st.get()));
  if (rc != SQLITE_DONE) return sql_error(db_, "list");
  return out;
}

Result<std::optional<SessionRow>> SessionStore::get(const std::string& id) const {
  const std::string sql = select_sql("WHERE id = ?;");
  SqliteStatement st(db_, sql.c_str());
  if (!st.get()) return sql_error(db_, "prepare get");
  st.bind(1, id);
  const int rc = sqlite3_step(st.get());
  if (rc == SQLITE_ROW) return std::optional<SessionRow>(row_from(st.get()));
  if (rc != SQLITE_DONE) return sql_error(db_, "get " + id);
  return std::optional<SessionRow>();
}

}  // namespace calstand::daemon
