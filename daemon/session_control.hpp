#pragma once
// What the io_context thread may tell a running session, and what the session tells back.
// Commands go one way through atomics (abort, interrupt, confirm), which the table thread
// polls at every wait; updates go the other way as immutable SessionUpdate values posted to
// the io_context. Nothing else is shared.

#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "drivers/table_driver.hpp"
#include "session/session_state.hpp"

namespace calstand::daemon {

struct SessionControl {
  std::atomic<bool> abort{false};      // POST …/abort
  std::atomic<bool> interrupt{false};  // SIGTERM: stop the table, leave the session resumable
  std::atomic<int> confirms{0};        // POST …/confirm while waiting
};

struct SessionUpdate {
  std::string id;
  SessionState state = SessionState::queued;
  int step = 0;  // finished steps
  int steps = 0;
  double eta_s = 0.0;
  std::string error;
  std::string prompt;                      // while waiting
  std::optional<nlohmann::json> step_row;  // set once per finished step: that step's summary
  std::optional<nlohmann::json> summary;   // set at the end: outcome and headline figures
  std::optional<nlohmann::json> live;  // the live estimate (live_estimate.hpp), once it has a step
  // At the end: record.json's text when the runner could not write it (disk full, EIO); the
  // backend keeps it and writes it as soon as the disk allows (pending_writes.hpp).
  std::optional<std::string> unwritten_record;
  std::string started_utc, ended_utc;
};

// The table as last read, for GET /v1/stand and /metrics.
struct TableSnapshot {
  bool connected = false;
  std::string error;
  drivers::TableState state;
  uint64_t modbus_errors = 0;
  uint64_t moves = 0;
  double last_move_s = 0.0;
  double move_seconds_total = 0.0;
};

}  // namespace calstand::daemon
