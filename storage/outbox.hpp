#pragma once
// The lab outbox: finished sessions waiting to be sent to the lab database
// (docs/lab-database.md), a table `lab_outbox` in state_dir/standd.db beside `sessions`.
//
// Why an outbox: the session's end and the promise to send it must be one fact. The message is
// written by SessionStore::upsert(row, message) in the same SQLite transaction as the row that
// ends the session, so a crash, a full disk or a lab database that is down can never leave a
// finished session that nobody will send, nor a message for a session the index does not
// show finished. A delivery thread (daemon/lab_delivery.hpp) takes the oldest message, sends
// it, and removes it only once the database has committed it: at least once on the wire; the
// database's upsert by id makes that exactly once in its table.
//
// One message per session: putting a session that is already waiting replaces its message
// with the newer one under a new sequence number, so that a sender still busy with the older
// copy removes only that (remove() is by sequence number) and the newer one is sent after it.
//
// Order: oldest first, except that a message the database refused kAttemptsBeforeLast times
// (note_failure) goes behind the others: one message the server cannot take (a value it
// rejects) must not hold up every later session. Only refusals of the message count; a
// database that cannot be reached is no fault of the message and keeps the order.
//
// Outbox (below) is the delivery thread's own connection to standd.db (WAL: its reads never
// wait for the io thread's writer; its writes are one-row transactions). SessionStore keeps
// the io thread's.

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>

#include "common/result.hpp"

namespace calstand::daemon {

struct OutboxMessage {
  int64_t seq = 0;  // delivery order: oldest first
  std::string session_id;
  std::string payload;  // JSON (storage/lab_message.hpp)
  int64_t attempts = 0;
  std::string last_error;
};

namespace outbox {
// The table, created if missing; part of SessionStore::open's schema.
Result<void> create_table(sqlite3* db);
// Within the caller's transaction.
Result<void> put(sqlite3* db, const std::string& session_id, const std::string& payload);
Result<int64_t> depth(sqlite3* db);
}  // namespace outbox

class Outbox {
 public:
  static constexpr int kAttemptsBeforeLast = 5;
  static Result<Outbox> open(const std::string& path);
  Outbox(Outbox&& other) noexcept : db_(other.db_) { other.db_ = nullptr; }
  Outbox& operator=(Outbox&&) = delete;
  Outbox(const Outbox&) = delete;
  ~Outbox();

  Result<std::optional<OutboxMessage>> oldest();
  Result<void> remove(int64_t seq);  // delivered; a replacement put meanwhile stays
  Result<void> note_failure(int64_t seq, const std::string& error);  // the database refused it
  Result<int64_t> depth() { return outbox::depth(db_); }

 private:
  explicit Outbox(sqlite3* db) : db_(db) {}
  sqlite3* db_;
};

}  // namespace calstand::daemon
