#pragma once
// The lab outbox message of a finished session (docs/lab-database.md): one JSON document with
// every column of calstand_sessions and the rows of calstand_positions, built once when the
// session ends from its index row and its directory (record.json, result.json, positions.csv).
// It is complete in itself, so that delivery days later neither reads the directory (which
// may be gone) nor depends on what standd's configuration says by then.
//
// Keys: id, station, dut, plan, label, outcome, state, started, ended (ISO 8601 UTC or null),
// software_version, config_hash, result (result.json or null), record (record.json or null),
// positions: [{index, kind, t_start_s, t_end_s, samples, cmd_deg: {AXIS: deg}, enc_deg,
// qw, qx, qy, qz, acc_{x,y,z}_mps2, gyro_{x,y,z}_radps, acc_std_{x,y,z}_mps2,
// gyro_std_{x,y,z}_radps, rate_{x,y,z}_radps}] (null where a row lacks the value).
//
// A file that cannot be read or parsed leaves its key null and the message is still sent:
// the lab should learn of a session whose directory is damaged, not lose it.

#include <nlohmann/json.hpp>
#include <string>

#include "session/session_state.hpp"
#include "storage/session_store.hpp"

namespace calstand::daemon {

// done, failed, aborted: the states a session is sent to the lab database in (an interrupted
// session may still be resumed; it is sent when it finishes).
bool goes_to_lab(SessionState s);

struct LabIdentity {
  std::string station;
  std::string config_sha256;
  std::string software_version;
};

nlohmann::json lab_message(const SessionRow& row, const std::string& session_dir,
                           const LabIdentity& who);

}  // namespace calstand::daemon
