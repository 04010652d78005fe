#include "session/plan_summary.hpp"

#include "common/located_error.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/plan.hpp"
#include "planning/plan_json.hpp"
#include "planning/travel_plan.hpp"
#include "session/plan_admission.hpp"

namespace calstand::daemon {

namespace {

nlohmann::json observability_json(const plans::TriadCheck& c) {
  return {{"rank", c.report.rank}, {"unobservable", c.report.unobservable}};
}

const char* kind_name(plans::StepKind k) {
  return k == plans::StepKind::rate_step ? "rate"
         : k == plans::StepKind::prompt  ? "prompt"
                                         : "static";
}

// The plan's own step with its planned travel (one entry of travel_json's "steps").
nlohmann::json position_json(const plans::PlanStep& s, nlohmann::json travel) {
  travel["kind"] = kind_name(s.kind);
  travel["angles_deg"] = nlohmann::json::object();
  for (const auto& [axis, angle] : s.angles_deg) travel["angles_deg"][axis] = angle;
  if (s.kind == plans::StepKind::rate_step) {
    travel["rate_axis"] = s.rate_axis;
    travel["rate_dps"] = s.rate_dps;
    travel["revolutions"] = s.revolutions;
  }
  if (!s.prompt.empty()) travel["prompt"] = s.prompt;
  if (s.allan_record) travel["record"] = "allan";
  return travel;
}

PlanDescription refused(const std::string& name, const std::string& source,
                        const std::string& message) {
  return {plan_error_json(name, source, message), 422};
}

}  // namespace

nlohmann::json plan_error_json(const std::string& name, const std::string& source,
                               const std::string& message) {
  return {{"name", name}, {"source", source}, {"error", message}};
}

PlanDescription describe_plan(const std::string& name, const std::string& text,
                              const std::string& source, const config::StandConfig& config,
                              const calibration::StandChain& chain, bool with_positions) {
  plans::Plan plan;
  std::vector<plans::NominalStep> nominal;
  std::vector<plans::TravelAxis> axes;
  plans::TravelPlan travel;
  plans::PlanCheck check;
  try {
    plan = plans::parse_plan(text, source);
    if (auto misfit = stand_misfit(plan, config)) return refused(name, source, *misfit);
    nominal = plans::nominal_steps(plan, chain);
    axes = plans::travel_axes(config.table);
    travel = plans::plan_travel({plan.source_name,
                                 axes,
                                 plans::travel_steps(plan, config.table),
                                 std::vector<double>(axes.size(), 0.0),
                                 0,
                                 {}});
    if (travel.refusal) return refused(name, source, travel.refusal->error.what());
    check = check_solved_steps(plan, nominal, config);
  } catch (const LocatedError& e) {
    return refused(name, source, e.what());
  } catch (const std::exception& e) {
    // Anything else a plan provokes is its own entry too: the listing never fails for one file.
    return refused(name, source, source + ": " + e.what());
  }
  PlanDescription d;
  d.json = {{"name", name},
            {"description", plan.description},
            {"source", source},
            {"steps", plan.steps.size()},
            {"duration_s", plans::plan_duration_s(plan)},
            {"triads", plans::calibrated_triads_json(plan)},
            {"observability", nlohmann::json::object()}};
  // Only the triads the plan calibrates: a gyroscope a static plan never meant to resolve is not
  // "unobservable" in any useful sense (docs/openapi.yaml's Observability, by `triads`).
  if (plan.calibrate_accelerometer)
    d.json["observability"]["accelerometer"] = observability_json(check.accelerometer);
  if (plan.calibrate_gyroscope)
    d.json["observability"]["gyroscope"] = observability_json(check.gyroscope);
  if (with_positions) {
    const nlohmann::json steps = plans::travel_json(travel, axes)["steps"];
    nlohmann::json positions = nlohmann::json::array();
    for (size_t i = 0; i < plan.steps.size(); ++i)
      positions.push_back(position_json(plan.steps[i], steps.at(i)));
    d.json["positions"] = positions;
  }
  return d;
}

}  // namespace calstand::daemon
