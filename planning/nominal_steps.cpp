#include "planning/nominal_steps.hpp"

#include <cmath>

#include "common/located_error.hpp"

namespace calstand::plans {

std::vector<NominalStep> nominal_steps(const Plan& plan, const calibration::StandChain& chain) {
  std::vector<NominalStep> out;
  std::vector<double> angles(chain.axis_count(), 0.0);
  std::optional<Eigen::Vector3d> remount;
  calibration::StandChain current = chain;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& s = plan.steps[i];
    const std::string at = "step[" + std::to_string(i + 1) + "]";
    for (const auto& [name, angle] : s.angles_deg) {
      const int k = chain.axis_index(name);
      if (k < 0)
        throw LocatedError(plan.source_name, s.line, at + ".angles_deg." + name,
                           "the stand has no axis \"" + name + "\"");
      angles[k] = angle;
    }
    if (s.kind == StepKind::prompt && s.mount_ek_deg) {
      remount = *s.mount_ek_deg;
      current = chain.with_mount(*remount);
    }
    NominalStep n;
    n.step_index = static_cast<int>(i);
    n.kind = s.kind;
    n.angles_deg = angles;
    n.A = current.dcm(angles);
    n.remount_ek_deg = remount;
    if (s.kind == StepKind::rate_step) {
      n.rate_axis = chain.axis_index(s.rate_axis);
      if (n.rate_axis < 0)
        throw LocatedError(plan.source_name, s.line, at + ".rate_dps." + s.rate_axis,
                           "the stand has no axis \"" + s.rate_axis + "\"");
      n.rate_dps = s.rate_dps;
      n.spin_body_radps =
          current.spin_axis_body(angles, n.rate_axis) * (s.rate_dps * calibration::kDegToRad);
      n.dwell_s = s.revolutions * 360.0 / std::abs(s.rate_dps);
    } else {
      n.dwell_s = plan.dwell_for(s);
    }
    out.push_back(n);
  }
  return out;
}

}  // namespace calstand::plans
