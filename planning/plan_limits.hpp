#pragma once
// The bounds a plan's numbers must keep before a stand runs it. Each one stops a plan that
// parses but would misbehave: a settle of 1e300 s (a session stuck in `settling`), a rate of
// 1e-300 °/s (an ETA of 1e302 s), 10⁵ steps, a 50 MB file. They are checked against the stand
// because max_rate_dps is the stand's. (TOML's `nan` and `inf` are refused where the reader
// reads them; the finiteness checks here hold for a Plan from any source.)
//
//   settle_s, dwell_s (the plan's and every step's)   finite, 0..3600 s (dwell > 0)
//   a rate step's acquisition, revolutions·360/|rate|  at most 3600 s
//   |rate_dps|                                          0.1 °/s .. max_rate_dps of the axis
//   angles_deg, mount angles                            finite
//   steps                                               at most 10,000
//   the plan's text                                     at most 1 MiB
//   the whole plan's duration (moves at max_rate_dps)   finite
// Every problem is a LocatedError at the step's line, key "step[N].…" as in validate_plan.hpp.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "common/located_error.hpp"
#include "config/stand_config.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

inline constexpr double kMaxSettleS = 3600.0;
inline constexpr double kMaxDwellS = 3600.0;
inline constexpr double kMinRateDps = 0.1;
inline constexpr std::size_t kMaxPlanSteps = 10000;
inline constexpr std::size_t kMaxPlanBytes = 1024 * 1024;

// Every bound the plan breaks (empty: none); the text size is plan.source_bytes. Called by
// validate_plan_against_stand, so every user of a plan (standd's admission, standcal) gets it.
std::vector<LocatedError> check_plan_limits(const Plan& plan, const config::StandConfig& stand);

// The one bound that must be checked before parsing: a text over kMaxPlanBytes is refused
// unread (a 50 MB file costs the parser seconds and hundreds of MB).
std::optional<LocatedError> check_plan_size(std::size_t text_bytes, const std::string& source_name);

}  // namespace calstand::plans
