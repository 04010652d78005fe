#pragma once
// Whether a plan's steps make sense on a stand (docs/plans.md, docs/api.md's 422): every axis a
// step names exists, static steps give every axis, rates are within max_rate_dps on an axis that
// has a rate register, and every number within the bounds of planning/plan_limits.hpp. Whether the
// plan's travel stays within the axes' soft limits is travel planning's question
// (planning/travel_plan.hpp: it may choose k·360° equivalents), and observability another
// (planning/plan_observability.hpp).

#include <vector>

#include "common/located_error.hpp"
#include "config/stand_config.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

// Every problem found, each located at its step's line in the plan source ("steps" key
// "step[N].angles_deg.inner", N from 1). Empty: the plan fits the stand.
std::vector<LocatedError> validate_plan_against_stand(const Plan& plan,
                                                      const config::StandConfig& stand);

}  // namespace calstand::plans
