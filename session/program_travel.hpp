#pragma once
// Travel planning (planning/travel_plan.hpp) for a StepProgram: the program's steps as the
// planner sees them, and the planner's choice written back into the steps (target_deg,
// low_deg, high_deg). Admission plans from the table's last known angles; the session engine
// plans again from the encoders it reads at the session's start (a resumed session from where
// the table actually stands, not from where the interrupted run left it).

#include <vector>

#include "config/stand_config.hpp"
#include "planning/travel_plan.hpp"
#include "session/step_program.hpp"

namespace calstand::daemon {

// Plans steps [first_step, end) from start_deg and, when the plan fits, writes the targets
// into those steps. The returned plan says whether it fits (refusal) and how long it takes.
plans::TravelPlan plan_program_travel(StepProgram& program, const config::TableConfig& table,
                                      const std::vector<double>& start_deg, int first_step);

}  // namespace calstand::daemon
