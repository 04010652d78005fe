#pragma once
// Whether a plan can run on a stand (SPEC §6, §7 "422 … outside axis limits"): every axis a
// step names exists, static steps give every axis, angles lie within [min_deg, max_deg], rates
// within max_rate_dps on an axis that has a rate register and can turn freely, and every
// number within the bounds of plans/plan_limits.hpp. Observability is a separate question
// (plans/plan_observability.hpp).

#include <vector>

#include "common/located_error.hpp"
#include "config/stand_config.hpp"
#include "plans/plan.hpp"

namespace calstand::plans {

// Every problem found, each located at its step's line in the plan source ("steps" key
// "step[N].angles_deg.inner", N from 1). Empty: the plan fits the stand.
std::vector<LocatedError> validate_plan_against_stand(const Plan& plan,
                                                      const config::StandConfig& stand);

}  // namespace calstand::plans
