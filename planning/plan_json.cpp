#include "planning/plan_json.hpp"

namespace calstand::plans {

namespace {

nlohmann::json sigma_json(const TriadCheck& c) {
  auto v = [&](int k) -> nlohmann::json {
    return c.report.estimable[k] ? nlohmann::json(c.sigma(k)) : nlohmann::json(nullptr);
  };
  return {{"bias", {v(0), v(1), v(2)}},
          {"scale_error", {v(3), v(4), v(5)}},
          {"nonorthogonality", {{"xy", v(6)}, {"xz", v(7)}, {"yz", v(8)}}}};
}

}  // namespace

nlohmann::json triad_check_json(const TriadCheck& c, bool calibrated) {
  nlohmann::json j = {
      {"rank", c.report.rank},
      {"condition_number",
       c.report.rank > 0 ? nlohmann::json(c.report.condition_number) : nlohmann::json(nullptr)},
      {"sigma", sigma_json(c)},
      {"unobservable", c.report.unobservable},
      {"rows", c.rows},
      {"calibrate", calibrated},
      {"fully_observable", c.fully_observable()}};
  if (!c.note.empty()) j["note"] = c.note;
  return j;
}

nlohmann::json travel_json(const TravelPlan& t, const std::vector<TravelAxis>& axes) {
  nlohmann::json j = {{"ok", t.ok()}, {"start_deg", nlohmann::json::object()}};
  for (const auto& a : axes) j["start_deg"][a.name] = 0.0;
  if (t.refusal) {
    j["refusal"] = {{"step", t.refusal->step + 1},
                    {"axis", axes[static_cast<size_t>(t.refusal->axis)].name},
                    {"angle_deg", t.refusal->angle_deg},
                    {"message", t.refusal->error.what()}};
    return j;
  }
  j["duration_s"] = t.duration_s;
  nlohmann::json steps = nlohmann::json::array();
  for (size_t i = 0; i < t.steps.size(); ++i) {
    const StepTravel& s = t.steps[i];
    nlohmann::json st = {{"step", i + 1}, {"duration_s", s.duration_s}};
    for (size_t k = 0; k < axes.size(); ++k) {
      const std::string& n = axes[k].name;
      st["target_deg"][n] =
          s.target_deg[k] ? nlohmann::json(*s.target_deg[k]) : nlohmann::json(nullptr);
      st["low_deg"][n] = s.low_deg[k];
      st["high_deg"][n] = s.high_deg[k];
      st["end_deg"][n] = s.end_deg[k];
    }
    if (s.spin_axis >= 0)
      st["spin"] = {{"axis", axes[static_cast<size_t>(s.spin_axis)].name}, {"deg", s.spin_deg}};
    steps.push_back(st);
  }
  j["steps"] = steps;
  return j;
}

double plan_duration_s(const Plan& plan) {
  double duration_s = 0.0;
  for (const auto& step : plan.steps) duration_s += step_duration_s(plan, step);
  return duration_s;
}

nlohmann::json calibrated_triads_json(const Plan& plan) {
  nlohmann::json j = nlohmann::json::array();
  if (plan.calibrate_accelerometer) j.push_back("accelerometer");
  if (plan.calibrate_gyroscope) j.push_back("gyroscope");
  return j;
}

}  // namespace calstand::plans
