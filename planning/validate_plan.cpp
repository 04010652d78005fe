#include "planning/validate_plan.hpp"

#include <cmath>

#include "common/format_number.hpp"
#include "planning/plan_limits.hpp"

namespace calstand::plans {

std::vector<LocatedError> validate_plan_against_stand(const Plan& plan,
                                                      const config::StandConfig& stand) {
  std::vector<LocatedError> out = check_plan_limits(plan, stand);
  if (plan.steps.size() > kMaxPlanSteps) return out;
  const auto& axes = stand.table.axes;
  auto find = [&](const std::string& name) -> const config::TableAxis* {
    for (const auto& a : axes)
      if (a.name == name) return &a;
    return nullptr;
  };
  std::string known;
  for (const auto& a : axes) known += (known.empty() ? "" : ", ") + a.name;

  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& s = plan.steps[i];
    const std::string at = "step[" + std::to_string(i + 1) + "]";
    auto problem = [&](const std::string& key, const std::string& what) {
      out.emplace_back(plan.source_name, s.line, at + "." + key, what);
    };
    for (const auto& [name, angle] : s.angles_deg) {
      const config::TableAxis* a = find(name);
      if (!a) {
        problem("angles_deg." + name,
                "the stand has no axis \"" + name + "\" (it has " + known + ")");
      } else if (!std::isfinite(angle)) {
        problem("angles_deg." + name, "must be a finite angle");
      }
    }
    if (s.kind == StepKind::rate_step) {
      const config::TableAxis* a = find(s.rate_axis);
      if (!a) {
        problem("rate_dps." + s.rate_axis,
                "the stand has no axis \"" + s.rate_axis + "\" (it has " + known + ")");
      } else {
        if (!a->rate)
          problem("rate_dps." + s.rate_axis, "axis \"" + a->name + "\" has no rate register");
        if (std::abs(s.rate_dps) > a->max_rate_dps)
          problem("rate_dps." + s.rate_axis, message_number(std::abs(s.rate_dps)) +
                                                 "°/s exceeds max_rate_dps " +
                                                 message_number(a->max_rate_dps) + "°/s");
      }
    }
    // Every axis but a spinning one must have a stated angle on a static or rate step: the
    // attitude would otherwise depend on where the previous step left the table.
    if (s.kind != StepKind::prompt) {
      for (const auto& a : axes) {
        if (s.kind == StepKind::rate_step && a.name == s.rate_axis) continue;
        if (!s.angles_deg.count(a.name))
          problem("angles_deg", "the angle of axis \"" + a.name + "\" is missing");
      }
    } else if (!s.angles_deg.empty()) {
      for (const auto& a : axes)
        if (!s.angles_deg.count(a.name))
          problem("angles_deg", "the angle of axis \"" + a.name +
                                    "\" is missing (a prompt step gives all angles or none)");
    }
  }
  return out;
}

}  // namespace calstand::plans
