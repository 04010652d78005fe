#pragma once
// The text of `standctl plans` and `standctl plans NAME` from GET /v1/plans and
// GET /v1/plans/{name} (docs/api.md; strings already terminal-safe).
//   plans: one line a plan, NAME STEPS DURATION TRIADS UNOBSERVABLE (on this stand; "-" when
//          every triad the plan calibrates reaches rank 9), a broken plan with its error;
//   NAME:  a header (name, description, source, steps, duration, triads, observability) and
//          a table of the planned steps: kind, the plan's angles, the planned targets, spin.

#include <nlohmann/json.hpp>
#include <string>

namespace calstand::standctl {

std::string plans_text(const nlohmann::json& listing);
std::string plan_text(const nlohmann::json& plan);

}  // namespace calstand::standctl
