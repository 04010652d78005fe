#pragma once
// What standd finds of one session at startup, from its index row and its directory. The
// directory is the truth for a session the index shows unfinished (a crash, or a disk that
// was full when the end was recorded): a readable record.json decides its outcome
// (pass/fail → done, error → failed, aborted), otherwise it is `interrupted` with `step` = the
// rows of positions.csv, resumable.
//
// Damage never stops startup: a record.json that is not a JSON object, lacks a known outcome
// or has a field of the wrong type (a number for "reason"), or a positions.csv that does not
// parse, is reported in `damaged` ("record.json: reason is a number, expected a string") and
// the session is still listed; the rest load. Temporary files (NAME.tmp) left by a write that
// never finished are removed: they are never valid and may hold the space a disk lacks.

#include <string>

#include "storage/session_store.hpp"

namespace calstand::daemon {

struct RecoveredSession {
  SessionRow row;        // as it should now be in the index
  std::string damaged;   // what is wrong with its files; empty when nothing is
  bool changed = false;  // row differs from the index: store it
};

RecoveredSession recover_session(const SessionRow& indexed, const std::string& state_dir);

// The outcome and reason of a record.json text, or what is wrong with it.
struct RecordOutcome {
  std::string outcome;  // pass | fail | error | aborted
  std::string reason;
  std::string damage;  // non-empty: the text is no usable record; outcome is empty
};
RecordOutcome read_record_outcome(const std::string& text);

}  // namespace calstand::daemon
