#include "session/program_travel.hpp"

namespace calstand::daemon {

namespace {

plans::StepKind kind_of(ProgramStep::Kind k) {
  switch (k) {
    case ProgramStep::Kind::rate_step:
      return plans::StepKind::rate_step;
    case ProgramStep::Kind::prompt_step:
      return plans::StepKind::prompt;
    case ProgramStep::Kind::static_step:
      break;
  }
  return plans::StepKind::static_step;
}

}  // namespace

plans::TravelPlan plan_program_travel(StepProgram& program, const config::TableConfig& table,
                                      const std::vector<double>& start_deg, int first_step) {
  plans::TravelRequest r;
  r.source_name = program.source_name;
  r.axes = plans::travel_axes(table);
  r.start_deg = start_deg;
  r.start_deg.resize(table.axes.size(), 0.0);
  r.first_step = first_step;
  for (const ProgramStep& s : program.steps) {
    plans::TravelStep t;
    t.kind = kind_of(s.kind);
    t.angles_deg = s.angles_deg;
    t.angles_deg.resize(table.axes.size());
    t.rate_axis = s.rate_axis;
    t.rate_dps = s.rate_dps;
    t.revolutions = s.revolutions;
    t.settle_s = s.settle_s;
    t.dwell_s = s.dwell_s;
    t.line = s.line;
    r.steps.push_back(std::move(t));
  }
  plans::TravelPlan plan = plans::plan_travel(r);
  if (!plan.ok()) return plan;
  for (size_t i = static_cast<size_t>(std::max(0, first_step)); i < program.steps.size(); ++i) {
    program.steps[i].target_deg = plan.steps[i].target_deg;
    program.steps[i].low_deg = plan.steps[i].low_deg;
    program.steps[i].high_deg = plan.steps[i].high_deg;
  }
  return plan;
}

}  // namespace calstand::daemon
