#pragma once
// What GET /v1/plans and GET /v1/plans/{name} say about one plan file on this stand
// (docs/api.md): from its text, the same checks admission makes, without running anything.
//
// Summary: {"name" (the file's name without .toml, what POST /v1/sessions takes), "description",
// "source" (the file), "steps", "duration_s" (settling and acquisition, no moves), "triads" (the
// triads the plan calibrates), "observability": {"accelerometer": {"rank", "unobservable"},
// "gyroscope": {…}} (each triad of "triads", no other)}. A plan that does not parse, does not fit
// the stand's axes and rates, or whose travel from 0° leaves an axis's limits is {"name", "source",
// "error": located message} instead (status 422 for the single plan). Detail: the summary plus
// "positions": per step {"step" (from 1), "kind" (static | rate | prompt), "angles_deg" (the
// plan's, by axis), "rate_axis", "rate_dps", "revolutions" (rate), "prompt", and the planned travel
// of `standcal plan-check --json` (planning/plan_json.hpp): "target_deg", "low_deg", "high_deg",
// "end_deg", "spin", "duration_s"}. Pure: the caller reads the file.

#include <nlohmann/json.hpp>
#include <string>

#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"

namespace calstand::daemon {

struct PlanDescription {
  nlohmann::json json;
  int status = 200;  // 422: the plan does not parse or fit; json then carries "error"
};

PlanDescription describe_plan(const std::string& name, const std::string& text,
                              const std::string& source, const config::StandConfig& config,
                              const calibration::StandChain& chain, bool with_positions);

// The summary of a file that could not be read or is refused unread (too big, bad name).
nlohmann::json plan_error_json(const std::string& name, const std::string& source,
                               const std::string& message);

}  // namespace calstand::daemon
