#pragma once
// The two inputs of `standcal plan-check` and `standcal sensitivity`: a stand's standd.toml and
// a plan file, the plan checked against the stand's axes, limits and rates as standd would.
#include <optional>
#include <string>

#include "config/stand_config.hpp"
#include "planning/plan.hpp"

namespace calstand::standcal {

struct PlanForStand {
  config::StandConfig stand;
  plans::Plan plan;
};

// Throws LocatedError for a file that cannot be read or parsed; nullopt, after printing every
// problem of the plan on this stand to stderr ("standcal: FILE:LINE: key: what"), when the
// plan does not fit the stand.
std::optional<PlanForStand> load_plan_for_stand(const std::string& plan_path,
                                                const std::string& config_path);

// The same for a stand already loaded (one config read for several plans).
std::optional<plans::Plan> load_plan_for_stand(const std::string& plan_path,
                                               const config::StandConfig& stand);

}  // namespace calstand::standcal
