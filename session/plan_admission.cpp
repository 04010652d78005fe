#include "session/plan_admission.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <sstream>

#include "common/located_error.hpp"
#include "planning/noise_from_config.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/plan.hpp"
#include "planning/plan_limits.hpp"
#include "planning/plan_observability.hpp"
#include "planning/validate_plan.hpp"
#include "session/program_travel.hpp"

namespace calstand::daemon {

namespace {

std::unique_ptr<toml::node> toml_from_json(const nlohmann::json& j, const std::string& key);

toml::array toml_array(const nlohmann::json& j, const std::string& key) {
  toml::array a;
  for (const auto& e : j) a.push_back(*toml_from_json(e, key));
  return a;
}

std::unique_ptr<toml::node> toml_from_json(const nlohmann::json& j, const std::string& key) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      auto t = std::make_unique<toml::table>();
      for (const auto& [k, v] : j.items()) {
        // Plan keys and axis names are ASCII; toml++ 3.3 mis-reads others (toml_prescan.hpp).
        if (std::any_of(k.begin(), k.end(),
                        [](char c) { return static_cast<unsigned char>(c) >= 0x80; }))
          throw LocatedError("plan", 0, key.empty() ? k : key + "." + k, "keys are ASCII");
        t->insert(k, *toml_from_json(v, key.empty() ? k : key + "." + k));
      }
      return t;
    }
    case nlohmann::json::value_t::array:
      return std::make_unique<toml::array>(toml_array(j, key));
    case nlohmann::json::value_t::string:
      return std::make_unique<toml::value<std::string>>(j.get<std::string>());
    case nlohmann::json::value_t::boolean:
      return std::make_unique<toml::value<bool>>(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return std::make_unique<toml::value<int64_t>>(j.get<int64_t>());
    case nlohmann::json::value_t::number_float:
      return std::make_unique<toml::value<double>>(j.get<double>());
    default:
      throw LocatedError("plan", 0, key, "null is not a plan value");
  }
}

std::string unobservable_message(const std::string& triad, const plans::TriadCheck& check) {
  std::string names;
  for (const auto& u : check.report.unobservable) names += (names.empty() ? "" : ", ") + u;
  if (check.rows == 0) return triad + ": the plan has no step that excites it";
  return triad + ": rank " + std::to_string(check.report.rank) + " of 9, unobservable: " + names;
}

}  // namespace

std::string json_to_toml_text(const nlohmann::json& doc) {
  if (!doc.is_object()) throw LocatedError("plan", 0, "", "an inline plan must be a JSON object");
  auto node = toml_from_json(doc, "");
  std::ostringstream out;
  out << *node->as_table() << "\n";
  return out.str();
}

plans::PlanCheck check_solved_steps(const plans::Plan& plan,
                                    const std::vector<plans::NominalStep>& nominal,
                                    const config::StandConfig& config) {
  plans::Plan solved_plan = plan;
  std::vector<plans::NominalStep> solved_nominal;
  solved_plan.steps.clear();
  for (size_t i = 0; i < plan.steps.size(); ++i)
    if (!plan.steps[i].allan_record) {
      solved_plan.steps.push_back(plan.steps[i]);
      solved_nominal.push_back(nominal[i]);
    }
  return plans::check_plan(solved_plan, solved_nominal, config.site,
                           plans::noise_densities(config));
}

namespace {

// The plan resolved against the stand: axis names to indices, settle/dwell per step, limits.
StepProgram program_of(const plans::Plan& plan, const std::vector<plans::NominalStep>& nominal,
                       const config::StandConfig& config, const calibration::StandChain& chain) {
  StepProgram p;
  p.name = plan.name;
  p.source_name = plan.source_name;
  p.calibrate_accelerometer = plan.calibrate_accelerometer;
  p.calibrate_gyroscope = plan.calibrate_gyroscope;
  p.limits = plan.limits;
  p.stop_early = plan.stop_early;
  p.stop_early_gyroscope = plan.stop_early_gyroscope;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const plans::PlanStep& s = plan.steps[i];
    ProgramStep st;
    st.kind = s.kind == plans::StepKind::rate_step ? ProgramStep::Kind::rate_step
              : s.kind == plans::StepKind::prompt  ? ProgramStep::Kind::prompt_step
                                                   : ProgramStep::Kind::static_step;
    st.angles_deg.assign(config.table.axes.size(), std::nullopt);
    for (const auto& [name, angle] : s.angles_deg) st.angles_deg.at(chain.axis_index(name)) = angle;
    st.rate_axis = s.kind == plans::StepKind::rate_step ? chain.axis_index(s.rate_axis) : -1;
    st.rate_dps = s.rate_dps;
    st.revolutions = s.revolutions;
    st.prompt = s.prompt;
    st.settle_s = plan.settle_for(s);
    st.dwell_s = plan.dwell_for(s);
    st.dwell_target = plan.dwell_target_for(s);
    st.allan_record = s.allan_record;
    st.line = s.line;
    st.mount_ek_deg = nominal[i].remount_ek_deg.value_or(Eigen::Vector3d(
        config.stand.mount.alpha_deg, config.stand.mount.beta_deg, config.stand.mount.gamma_deg));
    p.steps.push_back(std::move(st));
  }
  return p;
}

// The 422 of an unobservable plan, or nothing. Noise recordings (record = "allan") are left
// out of the solve, so out of the check too.
std::optional<std::string> observability_refusal(const plans::Plan& plan,
                                                 const std::vector<plans::NominalStep>& nominal,
                                                 const config::StandConfig& config) {
  const plans::PlanCheck check = check_solved_steps(plan, nominal, config);
  if (check.ok()) return std::nullopt;
  std::string msg;
  if (plan.calibrate_accelerometer && !check.accelerometer.fully_observable())
    msg = unobservable_message("accelerometer", check.accelerometer);
  if (plan.calibrate_gyroscope && !check.gyroscope.fully_observable())
    msg += (msg.empty() ? "" : "; ") + unobservable_message("gyroscope", check.gyroscope);
  return "plan " + plan.name + " cannot calibrate on this stand: " + msg;
}

}  // namespace

std::optional<std::string> stand_misfit(const plans::Plan& plan,
                                        const config::StandConfig& config) {
  const auto problems = plans::validate_plan_against_stand(plan, config);
  if (problems.empty()) return std::nullopt;
  std::string msg;
  for (const auto& p : problems) msg += (msg.empty() ? "" : "; ") + std::string(p.what());
  return msg;
}

Admission admit_plan_text(const std::string& text, const std::string& source_name,
                          const config::StandConfig& config, const calibration::StandChain& chain,
                          const TravelStart& start) {
  Admission a;
  if (auto too_big = plans::check_plan_size(text.size(), source_name)) {
    a.refusal = {422, too_big->what()};
    return a;
  }
  plans::Plan plan;
  try {
    plan = plans::parse_plan(text, source_name);
  } catch (const LocatedError& e) {
    a.refusal = {400, e.what()};
    return a;
  }
  if (auto misfit = stand_misfit(plan, config)) {
    a.refusal = {422, *misfit};
    return a;
  }
  std::vector<plans::NominalStep> nominal;
  try {
    nominal = plans::nominal_steps(plan, chain);
  } catch (const LocatedError& e) {
    a.refusal = {422, e.what()};
    return a;
  }
  AdmittedPlan out;
  out.name = plan.name;
  out.plan_toml = text;
  out.program = program_of(plan, nominal, config, chain);
  // The table first: a plan that would drive an axis past its limits is refused whatever it
  // could calibrate.
  const plans::TravelPlan travel =
      plan_program_travel(out.program, config.table, start.table_deg, start.first_step);
  if (travel.refusal) {
    a.refusal = {422, travel.refusal->error.what()};
    return a;
  }
  if (auto why = observability_refusal(plan, nominal, config)) {
    a.refusal = {422, *why};
    return a;
  }
  a.plan = std::move(out);
  return a;
}

Admission admit_inline_plan(const nlohmann::json& plan, const config::StandConfig& config,
                            const calibration::StandChain& chain, const TravelStart& start) {
  std::string text;
  try {
    text = json_to_toml_text(plan);
  } catch (const LocatedError& e) {
    return {std::nullopt, {400, e.what()}};
  }
  return admit_plan_text(text, "plan", config, chain, start);
}

}  // namespace calstand::daemon
