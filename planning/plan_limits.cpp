#include "planning/plan_limits.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "common/format_number.hpp"

namespace calstand::plans {

namespace {

const config::TableAxis* axis_named(const config::StandConfig& stand, const std::string& name) {
  for (const auto& a : stand.table.axes)
    if (a.name == name) return &a;
  return nullptr;
}

// Seconds the steps take at the table plus their moves at each axis's max_rate_dps (a lower
// bound of what the session engine's ETA will say; it only has to be finite).
double plan_duration_s(const Plan& plan, const config::StandConfig& stand) {
  double total = 0.0;
  std::map<std::string, double> at;
  for (const PlanStep& s : plan.steps) {
    double move_s = 0.0;
    for (const auto& [name, angle] : s.angles_deg) {
      const config::TableAxis* a = axis_named(stand, name);
      const double rate = a && a->max_rate_dps > 0 ? a->max_rate_dps : 1.0;
      move_s = std::max(move_s, std::abs(angle - at[name]) / rate);
      at[name] = angle;
    }
    total += move_s + step_duration_s(plan, s);
  }
  return total;
}

class Checker {
 public:
  Checker(const Plan& plan, const config::StandConfig& stand, std::vector<LocatedError>& out)
      : plan_(plan), stand_(stand), out_(out) {}

  void plan_times() {
    seconds(plan_.settle_line, "settle_s", plan_.settle_s, kMaxSettleS);
    seconds(plan_.dwell_line, "dwell_s", plan_.dwell_s, kMaxDwellS);
  }

  void step(std::size_t i) {
    const PlanStep& s = plan_.steps[i];
    at_ = "step[" + std::to_string(i + 1) + "].";
    if (s.settle_s) seconds(s.line, at_ + "settle_s", *s.settle_s, kMaxSettleS);
    if (s.dwell_s) seconds(s.line, at_ + "dwell_s", *s.dwell_s, kMaxDwellS);
    for (const auto& [name, angle] : s.angles_deg)
      if (!std::isfinite(angle))
        problem(s.line, at_ + "angles_deg." + name, "must be a finite angle");
    if (s.mount_ek_deg && !s.mount_ek_deg->allFinite())
      problem(s.line, at_ + "mount", "the mount angles must be finite");
    if (s.kind == StepKind::rate_step) rate(s);
  }

 private:
  void rate(const PlanStep& s) {
    const std::string key = at_ + "rate_dps." + s.rate_axis;
    const double r = std::abs(s.rate_dps);
    if (!(r >= kMinRateDps)) {
      problem(s.line, key,
              message_number(s.rate_dps) + "°/s is below the least rate " +
                  message_number(kMinRateDps) + "°/s (a slower turn is no rate step)");
      return;
    }
    const config::TableAxis* a = axis_named(stand_, s.rate_axis);
    if (a && !(r <= a->max_rate_dps)) return;  // validate_plan names the max_rate_dps excess
    const double acquire_s = s.revolutions * 360.0 / r;
    if (!(acquire_s <= kMaxDwellS))
      problem(s.line, key,
              std::to_string(s.revolutions) + " revolutions at " + message_number(r) + "°/s take " +
                  message_number(acquire_s) + " s; a step acquires at most " +
                  message_number(kMaxDwellS) + " s");
  }

  void seconds(int line, const std::string& key, double v, double max) {
    if (!(v >= 0.0 && v <= max))
      problem(line, key, message_number(v) + " s is outside 0.." + message_number(max) + " s");
  }

  void problem(int line, const std::string& key, const std::string& what) {
    out_.emplace_back(plan_.source_name, line, key, what);
  }

  const Plan& plan_;
  const config::StandConfig& stand_;
  std::vector<LocatedError>& out_;
  std::string at_;
};

}  // namespace

std::optional<LocatedError> check_plan_size(std::size_t text_bytes,
                                            const std::string& source_name) {
  if (text_bytes <= kMaxPlanBytes) return std::nullopt;
  return LocatedError(source_name, 0, "plan",
                      std::to_string(text_bytes) + " bytes; a plan is at most " +
                          std::to_string(kMaxPlanBytes) + " bytes (1 MiB)");
}

std::vector<LocatedError> check_plan_limits(const Plan& plan, const config::StandConfig& stand) {
  std::vector<LocatedError> out;
  if (auto e = check_plan_size(plan.source_bytes, plan.source_name)) out.push_back(*e);
  if (plan.steps.size() > kMaxPlanSteps) {
    out.emplace_back(plan.source_name, plan.steps[kMaxPlanSteps].line, "step",
                     std::to_string(plan.steps.size()) + " steps; a plan has at most " +
                         std::to_string(kMaxPlanSteps));
    return out;  // one message, not ten thousand
  }
  Checker check(plan, stand, out);
  check.plan_times();
  for (std::size_t i = 0; i < plan.steps.size(); ++i) check.step(i);
  if (out.empty() && !std::isfinite(plan_duration_s(plan, stand)))
    out.emplace_back(plan.source_name, 0, "plan", "its duration is not finite");
  return out;
}

}  // namespace calstand::plans
