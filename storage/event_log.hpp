#pragma once
// EventLog: state_dir/sessions/<id>/events.jsonl, the append-only record of the events standd
// sent about one session, one JSON object a line: {"id":N,"event":"state","data":{…}}. The ids
// count from 1 in each session and never repeat, across daemon restarts too (the next id is
// one past the last line on disk), so a client that reconnects to GET …/events with
// `Last-Event-ID: N` gets exactly the events after N (docs/api.md). Each line is written with
// one write() on an O_APPEND descriptor and fdatasync()ed; a crash can tear only the last line,
// which read_event_log drops (and truncate_torn_tail cuts off at startup).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace calstand::daemon {

struct LoggedEvent {
  std::uint64_t id = 0;
  std::string event;
  nlohmann::json data;
};

struct EventLogContents {
  std::vector<LoggedEvent> events;  // in file order (ids ascending)
  std::uint64_t last_id = 0;        // 0: no event yet
  std::size_t good_bytes = 0;       // the length of the file up to its last whole line
  bool torn = false;                // bytes after good_bytes that are no whole line
};

inline constexpr const char* kEventLogName = "events.jsonl";

// Appends one event to the log at `path` (created 0640 when missing).
Result<void> append_event(const std::string& path, const LoggedEvent& e);

// The events with id > after_id (all of them for 0). A missing file is an empty log; a line
// that does not parse, or whose id does not grow, ends the log there (torn).
Result<EventLogContents> read_event_log(const std::string& path, std::uint64_t after_id = 0);

// Cuts a torn last line off, so that the next append starts on a fresh line.
Result<void> truncate_torn_tail(const std::string& path, const EventLogContents& c);

}  // namespace calstand::daemon
