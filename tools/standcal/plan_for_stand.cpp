#include "tools/standcal/plan_for_stand.hpp"

#include <iostream>

#include "config/load_config.hpp"
#include "config/read_text_file.hpp"
#include "planning/validate_plan.hpp"

namespace calstand::standcal {

std::optional<plans::Plan> load_plan_for_stand(const std::string& plan_path,
                                               const config::StandConfig& stand) {
  plans::Plan plan = plans::parse_plan(config::read_text_file(plan_path), plan_path);
  const auto problems = plans::validate_plan_against_stand(plan, stand);
  if (problems.empty()) return plan;
  for (const auto& p : problems) std::cerr << "standcal: " << p.what() << "\n";
  return std::nullopt;
}

std::optional<PlanForStand> load_plan_for_stand(const std::string& plan_path,
                                                const std::string& config_path) {
  PlanForStand in{config::load_stand_config(config_path), {}};
  auto plan = load_plan_for_stand(plan_path, in.stand);
  if (!plan) return std::nullopt;
  in.plan = std::move(*plan);
  return in;
}

}  // namespace calstand::standcal
