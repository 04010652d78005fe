#pragma once
// A Plan written back as plan TOML (docs/plans.md), for plans made by a program (`standcal
// plan-design`): what parse_plan reads back into the same plan. Pure: returns the text.
//
// Numbers are written in their shortest form that reads back to the same double, always with a
// decimal point or exponent where the key is a real (TOML's 60 would be an integer). Keys the
// writer cannot express are refused by design: a plan here is one that parse_plan made or
// could make (prompt steps with mounts, noise recordings, stop_early targets included).

#include <string>

#include "planning/plan.hpp"

namespace calstand::plans {

// header_comment: lines written first, each prefixed with "# " (empty lines as "#").
std::string plan_to_toml(const Plan& plan, const std::string& header_comment = "");

}  // namespace calstand::plans
