#pragma once
// Plan admission: from the "plan" of POST /v1/sessions (a named plan's text or an inline plan
// object) to a StepProgram the table thread can run, or the HTTP status that refuses it:
//   400 malformed (TOML/plan syntax, unknown keys),
//   422 the plan does not fit the stand (rates, axes, or its travel: followed through every
//       move and spin from where the table stands, with k·360° equivalents chosen by
//       planning/travel_plan.hpp, naming step, axis and angle) or leaves a triad it must
//       calibrate unobservable (naming the combinations).
// Finding a named plan in daemon.plans_dirs (404) is storage/plan_files.hpp's: this domain
// takes text and does no I/O.
// An inline plan (JSON) is turned into TOML text, which is what plan.toml stores: resume
// re-reads exactly what was run.
//
// Observability (the 422 check) is plans::check_plan on the plan's nominal attitudes with
// the noise densities of [imu.noise]: a triad the plan calibrates must reach rank 9.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/plan_observability.hpp"
#include "session/step_program.hpp"

namespace calstand::daemon {

struct AdmittedPlan {
  StepProgram program;
  std::string plan_toml;  // what goes to plan.toml
  std::string name;
};

struct Refusal {
  int status = 400;
  std::string message;
};

struct Admission {
  std::optional<AdmittedPlan> plan;
  Refusal refusal;  // when !plan
};

// Where travel planning starts: the table's angles as last read (empty: 0° on every axis),
// and the first step still to run (a resumed session).
struct TravelStart {
  std::vector<double> table_deg;
  int first_step = 0;
};

// An inline plan (a JSON object): its TOML text admitted as source "plan".
Admission admit_inline_plan(const nlohmann::json& plan, const config::StandConfig& config,
                            const calibration::StandChain& chain, const TravelStart& start = {});

// The same for TOML text (plan.toml of a session being resumed, or a named plan's file).
Admission admit_plan_text(const std::string& toml_text, const std::string& source_name,
                          const config::StandConfig& config, const calibration::StandChain& chain,
                          const TravelStart& start = {});

// What keeps the plan off this stand (validate_plan_against_stand's problems, joined by "; "),
// as admission's 422 and the plans listing say it; nullopt when it fits.
std::optional<std::string> stand_misfit(const plans::Plan& plan, const config::StandConfig& config);

// Observability as admission judges it: the plan's steps on the stand with [imu.noise], noise
// recordings (record = "allan") left out as the solve leaves them out.
plans::PlanCheck check_solved_steps(const plans::Plan& plan,
                                    const std::vector<plans::NominalStep>& nominal,
                                    const config::StandConfig& config);

// JSON value → TOML document text (objects → tables, arrays of objects → arrays of tables).
// Throws LocatedError for null or a non-object top level.
std::string json_to_toml_text(const nlohmann::json& doc);

}  // namespace calstand::daemon
