#pragma once
// Plan design (`standcal plan-design`, docs/plans.md "Designing a plan"): the attitudes, spins,
// order and dwell of a plan for one stand, chosen by an optimal-design search on the same noise
// model plan-check predicts with (plan_observability.hpp). Pure: no I/O, no clock.
//
// Model. Every candidate step contributes T · r rᵀ to the Fisher information of a triad's nine
// parameters (bias, scale errors, pairs; SI), with r the step's scalar regressor row in SI
// divided by the white-noise density and T the time its mean averages over: the dwell of a
// static step, the revolutions of a rate step. Dividing each parameter by its 1σ target makes
// the requirement "every diagonal element of the inverse information ≤ 1".
//
// Candidates. Static attitudes: every axis on a grid (15° on a one- or two-axis stand, 30° on
// three), inside the soft limits of a limited axis. Spins: every axis with a rate register, the
// other axes on a 30° grid, |rate| of max_rate_dps, ½ and ¼ of it (not below plan_limits.hpp's
// 0.1 °/s), both signs, 1–4 whole revolutions — only those whose spin-up, settling, revolutions
// and braking fit a limited axis's travel (travel_plan.hpp's spin_travel_deg).
//
// Search.
//   Accelerometer (static steps): for every count N of attitudes from 9 up, a Fedorov
//   exchange picks the N attitudes that minimise the worst target-normalised variance at unit
//   dwell (minimax variance: a match is per parameter, and the A-criterion's sum let single
//   parameters lag, costing about a tenth more dwell on the reference stand); the dwells then
//   follow from equal weights or a multiplicative iteration on Σ diag^16, the shorter, scaled
//   until the worst parameter meets its target (never below kMinDesignDwellS). The
//   accelerometer designs of the few shortest N are each completed by the gyroscope's; the
//   shortest whole plan, moves included, wins.
//   Gyroscope (rate steps, and static rows as far as the core uses them): greedy, each step
//   the candidate that removes the most target excess Σ max(diag, 1) per second it costs
//   (settling, spin-up, revolutions, braking), until every target is met; then every step
//   whose removal keeps the targets is removed, the costliest first, and revolutions are
//   lowered where the targets still hold.
//   Order: the static steps as a nearest-neighbour tour improved by 2-opt on the moves'
//   trapezoid durations, then the spins, alternating direction on an axis, nearest first.
//   The plan is then checked as any plan is: check_plan and plan_travel from 0° decide, and
//   the search repeats with tightened targets if the check finds a sigma above its target.
// Budget. For --budget-s the targets are τ·unit (unit = g or the stand's fastest rate in rad/s
//   for biases, 1 for scale errors and pairs) and τ is bisected to the smallest whose plan,
//   moves included, fits the budget: the smallest worst normalised sigma in that stand time.
//   τ starts at 1 %: looser targets are worth no plan.

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "calibration/triad_estimate.hpp"
#include "config/stand_config.hpp"
#include "planning/plan.hpp"
#include "planning/plan_observability.hpp"
#include "planning/travel_plan.hpp"

namespace calstand::plans {

inline constexpr double kMinDesignDwellS = 2.0;  // a mean over fewer seconds says little of σ

struct DesignRequest {
  bool accelerometer = true, gyroscope = true;
  // 1σ targets (SI, calibration::kParameterNames order) of each triad designed for; unset with
  // budget_s (the search chooses them).
  std::optional<calibration::Vector9d> acc_targets, gyro_targets;
  // Stand time (moves, settling and acquisition) the plan must fit in.
  std::optional<double> budget_s;
  double settle_s = 3.0;
  NoiseDensities noise;
  std::string name = "designed";
  std::string description;
  PlanLimits limits;  // copied into the plan
};

struct DesignResult {
  Plan plan;
  PlanCheck check;                // check_plan of the plan on the stand
  TravelPlan travel;              // from 0° on every axis
  double duration_s = 0.0;        // settling and acquisition (plan-check's duration_s)
  double worst_normalised = 0.0;  // max σ/unit over the triads designed for (Budget above)
  int candidates = 0;             // steps searched
};

struct DesignFailure {
  std::string reason;
};

// The designed plan, or why no plan of this stand meets the request.
std::variant<DesignResult, DesignFailure> design_plan(const config::StandConfig& stand,
                                                      const DesignRequest& request);

// max over parameters of σ_k / unit_k (Budget above), over the triads the plan calibrates.
double worst_normalised_sigma(const PlanCheck& check, const config::StandConfig& stand);

}  // namespace calstand::plans
