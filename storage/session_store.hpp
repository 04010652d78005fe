#pragma once
// SessionStore: the SQLite index of sessions, state_dir/standd.db (docs/api.md). WAL journal so
// that readers never wait for the writer and a crash loses at most the last transaction; the
// session directory stays the source of truth for the data (positions.csv, record.json), the
// index only says which sessions exist, their state and a summary. Used from the io_context
// thread only (one connection, no sharing). Mode 0640, its WAL and shared-memory files too
// (standd's umask 0027; an older, wider file is narrowed at open).
// The same file holds the lab outbox (storage/outbox.hpp): upsert(row, message) writes a
// finished session's row and its message for the lab database in one transaction.

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "session/session_state.hpp"

namespace calstand::daemon {

struct SessionRow {
  std::string id;
  SessionState state = SessionState::queued;
  int step = 0;   // finished steps
  int steps = 0;  // steps in the plan
  std::string plan_name;
  std::string dut;
  std::string label;
  std::string error;
  std::string created_utc;  // ISO 8601
  std::string started_utc;
  std::string ended_utc;
  std::string summary_json = "{}";  // outcome and headline figures once solved
};

class SessionStore {
 public:
  static Result<SessionStore> open(const std::string& path);
  SessionStore(SessionStore&& other) noexcept : db_(other.db_) { other.db_ = nullptr; }
  SessionStore& operator=(SessionStore&&) = delete;
  SessionStore(const SessionStore&) = delete;
  ~SessionStore();

  Result<void> upsert(const SessionRow& row);
  // The row and the session's lab outbox message, both or neither (one transaction).
  Result<void> upsert(const SessionRow& row, const std::string& lab_message);
  Result<int64_t> outbox_depth() const;
  Result<void> remove(const std::string& id);    // a session refused before it started
  Result<std::vector<SessionRow>> list() const;  // oldest first
  Result<std::optional<SessionRow>> get(const std::string& id) const;

 private:
  explicit SessionStore(sqlite3* db) : db_(db) {}
  Result<void> exec(const char* sql);
  sqlite3* db_;
};

}  // namespace calstand::daemon
