#pragma once
// PendingWrites: what storage could not take when it happened — a session's index row
// (SQLite) or a file of its directory (record.json) — kept in memory and written as soon as
// the disk allows. A session that fails because the disk is full must still read `failed`,
// with its reason, in the index and in record.json once there is space again, and after a
// restart; without this the index kept `acquiring` and a restart turned it `interrupted`.
// The StanddBackend retries every second while anything is pending, and once more when it is
// destroyed (shutdown). Only the newest row of a session is kept; a later successful write of
// that row makes the pending one obsolete. io_context thread only.

#include <cstddef>
#include <map>
#include <optional>
#include <string>

#include "common/result.hpp"
#include "storage/session_store.hpp"

namespace calstand::daemon {

class PendingWrites {
 public:
  // `lab_message`: the row ends the session and goes to the lab outbox with it (outbox.hpp).
  void row(const SessionRow& r, std::optional<std::string> lab_message = std::nullopt) {
    rows_[r.id] = {r, std::move(lab_message)};
  }
  void row_written(const std::string& id) { rows_.erase(id); }
  void file(const std::string& path, std::string bytes) { files_[path] = std::move(bytes); }

  bool empty() const { return rows_.empty() && files_.empty(); }
  std::size_t size() const { return rows_.size() + files_.size(); }

  // Tries every pending write once (files first: the session directory is the truth); what
  // fails stays. Returns the first error of this round, success when nothing failed.
  Result<void> retry(SessionStore& store);

 private:
  struct Row {
    SessionRow row;
    std::optional<std::string> lab_message;
  };
  std::map<std::string, Row> rows_;
  std::map<std::string, std::string> files_;  // path → bytes
};

}  // namespace calstand::daemon
