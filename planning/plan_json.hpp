#pragma once
// A plan on a stand as JSON, the one form `standcal plan-check --json` prints and standd's
// GET /v1/plans and /v1/plans/{name} answer (docs/api.md): what each triad can resolve and
// where the table goes. Pure: values in, JSON out.

#include <nlohmann/json.hpp>
#include <vector>

#include "planning/plan.hpp"
#include "planning/plan_observability.hpp"
#include "planning/travel_plan.hpp"

namespace calstand::plans {

// One triad of plan-check: rank, condition number, expected sigma, unobservable combinations,
// rows, whether the plan calibrates it, fully_observable (and "note" when rows were left out).
nlohmann::json triad_check_json(const TriadCheck& c, bool calibrated);

// The travel plan: {"ok", "start_deg", "duration_s", "steps": [{step (from 1), duration_s,
// target_deg, low_deg, high_deg, end_deg (per axis name; target null: no move), "spin"}]},
// or {"ok": false, "start_deg", "refusal": {step, axis, angle_deg, message}}.
nlohmann::json travel_json(const TravelPlan& t, const std::vector<TravelAxis>& axes);

// Seconds of settling and acquisition of every step (no moves, no operator).
double plan_duration_s(const Plan& plan);

// The triads the plan calibrates, by name: ["accelerometer", "gyroscope"].
nlohmann::json calibrated_triads_json(const Plan& plan);

}  // namespace calstand::plans
