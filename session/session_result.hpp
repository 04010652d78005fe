#pragma once
// The end of a session: solve the finished steps, judge the plan's limits, and build the two
// documents of the session directory (docs/formats.md, docs/api.md).
//
// The rows solved: every finished step but the noise recordings (record = "allan").
// result.json: the nonlinear solution with encoder angles (the one the daemon stands behind),
// plus "variants": linear × {encoder, commanded} and vector × {encoder, commanded}.
// Judging: each parameter group of a triad the plan calibrates (bias, scale_error,
// nonorthogonality: every component) passes when |estimate| ≤ limit; an unobservable
// component (null) fails its limit. No limits → outcome pass.
// record.json: id, dut, label, station, software_version, config_sha256, plan, started/ended
// (UTC ISO 8601), outcome pass|fail|error|aborted with reason, steps, and "parameters":
// one entry per component with a limit: {triad, parameter, value, sigma, limit, pass}.

#include <nlohmann/json.hpp>
#include <string>

#include "calibration/position.hpp"
#include "calibration/reference.hpp"
#include "session/step_program.hpp"

namespace calstand::daemon {

struct SolvedSession {
  nlohmann::json result;      // result.json
  nlohmann::json parameters;  // array for record.json
  bool pass = true;
  std::string reason;  // why it failed its limits
};

// Throws std::exception from the calibration core on degenerate input; the caller turns it
// into a failed session.
SolvedSession solve_session(const calibration::Positions& positions, const StepProgram& program,
                            const calibration::Site& site);

struct RecordInfo {
  std::string id, dut, label, station, config_sha256, plan_name;
  std::string started_utc, ended_utc;
  std::string outcome;  // pass | fail | error | aborted
  std::string reason;
  int steps_done = 0, steps = 0;
};

nlohmann::json make_record(const RecordInfo& info, const nlohmann::json& parameters);

const char* software_version();

}  // namespace calstand::daemon
