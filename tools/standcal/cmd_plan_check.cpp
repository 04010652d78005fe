// standcal plan-check PLAN.toml --config standd.toml [--json] (README.md): what a plan can
// identify on a stand, and where it takes the table, before anything moves. Exit 0 when every
// triad the plan calibrates is fully observable and the travel fits the axes' limits (travel
// planned from 0° on every axis, planning/travel_plan.hpp), 3 otherwise, 1 for a bad plan or
// config (every problem listed).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "config/make_stand_chain.hpp"
#include "planning/noise_from_config.hpp"
#include "planning/plan_json.hpp"
#include "planning/plan_observability.hpp"
#include "planning/travel_plan.hpp"
#include "tools/standcal/commands.hpp"
#include "tools/standcal/plan_for_stand.hpp"

namespace calstand::standcal {

namespace {

void print_triad(const char* title, const plans::TriadCheck& c, bool calibrated,
                 const char* bias_unit) {
  std::printf("%s%s: %d rows, rank %d of 9", title,
              calibrated ? "" : " (not calibrated by this plan)", c.rows, c.report.rank);
  if (c.report.rank > 0) std::printf(", condition number %.3g", c.report.condition_number);
  std::printf("\n");
  if (!c.note.empty()) std::printf("  note: %s\n", c.note.c_str());
  if (c.rows == 0) return;
  for (int k = 0; k < 9; ++k) {
    const char* unit = k < 3 ? bias_unit : "";
    if (c.report.estimable[k])
      std::printf("  %-22s expected 1σ %.3g %s\n", calibration::kParameterNames[k], c.sigma(k),
                  unit);
    else
      std::printf("  %-22s not observable\n", calibration::kParameterNames[k]);
  }
  for (const auto& u : c.report.unobservable) std::printf("  unobservable: %s\n", u.c_str());
}

std::string axis_list(const std::vector<plans::TravelAxis>& axes) {
  std::string out;
  for (const auto& a : axes) out += (out.empty() ? "" : ", ") + a.name;
  return out;
}

void print_travel(const plans::TravelPlan& t, const std::vector<plans::TravelAxis>& axes) {
  if (t.refusal) {
    std::printf("travel (from 0° on %s): DOES NOT FIT\n  %s\n", axis_list(axes).c_str(),
                t.refusal->error.what());
    return;
  }
  std::printf("travel (from 0° on %s): %.0f s with moves, planned angles:\n",
              axis_list(axes).c_str(), t.duration_s);
  for (size_t i = 0; i < t.steps.size(); ++i) {
    const plans::StepTravel& s = t.steps[i];
    std::printf("  step %3zu", i + 1);
    for (size_t k = 0; k < axes.size(); ++k) {
      if (s.target_deg[k])
        std::printf("  %s %9.3f°", axes[k].name.c_str(), *s.target_deg[k]);
      else
        std::printf("  %s %9s ", axes[k].name.c_str(), "stays");
      if (s.spin_axis == static_cast<int>(k))
        std::printf(" spins %+.1f° to %.1f°", s.spin_deg, s.end_deg[k]);
    }
    std::printf("\n");
  }
}

}  // namespace

void add_plan_check_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string plan, config;
    bool json = false;
    std::optional<double> acc_noise, gyro_noise;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("plan-check",
                                 "rank, condition number and expected sigma of a plan on a stand");
  cmd->add_option("plan", args->plan, "plan file (TOML, docs/plans.md)")->required();
  cmd->add_option("--config", args->config, "standd.toml of the stand")->required();
  cmd->add_flag("--json", args->json, "print the result as JSON");
  cmd->add_option("--acc-noise", args->acc_noise,
                  "accelerometer white noise, m/s²/√Hz (default [imu.noise] or 6e-4)");
  cmd->add_option("--gyro-noise", args->gyro_noise,
                  "gyroscope white noise, rad/s/√Hz (default [imu.noise] or 8.7e-5)");
  cmd->callback([args, &exit_code] {
    const auto input = load_plan_for_stand(args->plan, args->config);
    if (!input) {
      exit_code = 1;
      return;
    }
    const config::StandConfig& stand = input->stand;
    const plans::Plan& plan = input->plan;
    plans::NoiseDensities noise = plans::noise_densities(stand);
    if (args->acc_noise) noise.acc_mps2_per_rthz = *args->acc_noise;
    if (args->gyro_noise) noise.gyro_radps_per_rthz = *args->gyro_noise;
    if (!(noise.acc_mps2_per_rthz > 0) || !(noise.gyro_radps_per_rthz > 0)) {
      std::cerr << "standcal: --acc-noise and --gyro-noise must be greater than 0\n";
      exit_code = 2;
      return;
    }
    const auto check = plans::check_plan(plan, config::make_stand_chain(stand), stand.site, noise);
    const std::vector<plans::TravelAxis> axes = plans::travel_axes(stand.table);
    plans::TravelRequest request{plan.source_name,
                                 axes,
                                 plans::travel_steps(plan, stand.table),
                                 std::vector<double>(axes.size(), 0.0),
                                 0,
                                 {}};
    const plans::TravelPlan travel = plans::plan_travel(request);
    const bool ok = check.ok() && travel.ok();
    const double duration_s = plans::plan_duration_s(plan);  // without moves and operators
    if (args->json) {
      nlohmann::json j = {
          {"plan", plan.name},
          {"accelerometer",
           plans::triad_check_json(check.accelerometer, check.calibrate_accelerometer)},
          {"gyroscope", plans::triad_check_json(check.gyroscope, check.calibrate_gyroscope)},
          {"noise",
           {{"acc_density", noise.acc_mps2_per_rthz}, {"gyro_density", noise.gyro_radps_per_rthz}}},
          {"duration_s", duration_s},
          {"travel", plans::travel_json(travel, axes)},
          {"ok", ok}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("plan \"%s\": %zu steps on %s, %.0f s of settling and acquisition\n",
                  plan.name.c_str(), plan.steps.size(), args->config.c_str(), duration_s);
      print_triad("accelerometer", check.accelerometer, check.calibrate_accelerometer, "m/s²");
      print_triad("gyroscope", check.gyroscope, check.calibrate_gyroscope, "rad/s");
      print_travel(travel, axes);
      std::printf("%s\n", ok ? "ok: every calibrated triad is fully observable and the travel fits"
                          : !check.ok() ? "NOT OBSERVABLE: see the combinations above"
                                        : "TRAVEL DOES NOT FIT: see above");
    }
    if (travel.refusal) std::cerr << "standcal: " << travel.refusal->error.what() << "\n";
    exit_code = ok ? 0 : 3;
  });
}

}  // namespace calstand::standcal
