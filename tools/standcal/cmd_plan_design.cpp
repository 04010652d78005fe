// standcal plan-design --config standd.toml [--calibrate T,…] [--match PLAN.toml,…]
//   [--budget-s S] --out PLAN.toml [--json] (docs/plans.md, "Designing a plan"): a plan for this
// stand from an optimal-design search (planning/plan_design.hpp). --match: the shortest plan
// whose every expected sigma is at most the smallest the given plans reach; --budget-s: the
// smallest worst sigma in that stand time (both: the match, refused if it needs more time).
// The written plan is read back and checked as plan-check would before the command succeeds.
// Exit 0 written, 1 bad input, 2 bad usage, 3 no plan of this stand meets the request.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/version.hpp"
#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "planning/noise_from_config.hpp"
#include "planning/plan_design.hpp"
#include "planning/plan_json.hpp"
#include "planning/plan_toml.hpp"
#include "planning/validate_plan.hpp"
#include "tools/standcal/commands.hpp"
#include "tools/standcal/output_file.hpp"
#include "tools/standcal/plan_for_stand.hpp"

namespace calstand::standcal {

namespace {

using calibration::Vector9d;

struct Matched {
  std::optional<Vector9d> acc, gyro;  // the smallest sigma of the plans calibrating the triad
  std::optional<plans::TriadLimits> acc_limits, gyro_limits;
  double settle_s = 0.0;
  double duration_s = 0.0;  // settling and acquisition, all plans together
  double stand_s = 0.0;     // with moves, each from 0°
  std::vector<std::string> names;
};

std::optional<double> tighter(std::optional<double> a, std::optional<double> b) {
  if (a && b) return std::min(*a, *b);
  return a ? a : b;
}

std::optional<plans::TriadLimits> tighter(const std::optional<plans::TriadLimits>& a,
                                          const std::optional<plans::TriadLimits>& b) {
  if (!a || !b) return a ? a : b;
  return plans::TriadLimits{tighter(a->bias, b->bias), tighter(a->scale_error, b->scale_error),
                            tighter(a->nonorthogonality, b->nonorthogonality)};
}

// Throws LocatedError for a plan that does not fit the stand or leaves a parameter of a triad
// it calibrates unobservable (it sets no target for that parameter).
Matched read_matched(const std::vector<std::string>& paths, const config::StandConfig& stand,
                     const plans::NoiseDensities& noise) {
  Matched m;
  const auto chain = config::make_stand_chain(stand);
  const auto axes = plans::travel_axes(stand.table);
  for (const std::string& path : paths) {
    const auto plan = load_plan_for_stand(path, stand);
    if (!plan) throw LocatedError(path, 0, "", "does not fit the stand (see above)");
    const plans::PlanCheck c = plans::check_plan(*plan, chain, stand.site, noise);
    auto take = [&](bool calibrates, const plans::TriadCheck& t, std::optional<Vector9d>& into,
                    const char* triad) {
      if (!calibrates) return;
      if (!t.fully_observable())
        throw LocatedError(path, 0, "",
                           std::string("leaves ") + triad +
                               " parameters unobservable on this stand: it sets no target "
                               "for them (standcal plan-check names them)");
      into = into ? Vector9d(into->cwiseMin(t.sigma)) : t.sigma;
    };
    take(plan->calibrate_accelerometer, c.accelerometer, m.acc, "accelerometer");
    take(plan->calibrate_gyroscope, c.gyroscope, m.gyro, "gyroscope");
    m.acc_limits = tighter(m.acc_limits, plan->limits.accelerometer);
    m.gyro_limits = tighter(m.gyro_limits, plan->limits.gyroscope);
    m.settle_s = std::max(m.settle_s, plan->settle_s);
    m.duration_s += plans::plan_duration_s(*plan);
    const plans::TravelPlan t = plans::plan_travel({path,
                                                    axes,
                                                    plans::travel_steps(*plan, stand.table),
                                                    std::vector<double>(axes.size(), 0.0),
                                                    0,
                                                    {}});
    if (!t.ok())
      throw LocatedError(path, 0, "",
                         std::string("its travel does not fit: ") + t.refusal->error.what());
    m.stand_s += t.duration_s;
    m.names.push_back(plan->name);
  }
  return m;
}

std::string sigma_line(const char* triad, const plans::TriadCheck& c,
                       const std::optional<Vector9d>& target) {
  std::ostringstream out;
  out << triad << " expected 1σ (target):";
  for (int k = 0; k < 9; ++k) {
    char buf[64];
    if (target)
      std::snprintf(buf, sizeof buf, " %s %.3g (%.3g)", calibration::kParameterNames[k], c.sigma(k),
                    (*target)(k));
    else
      std::snprintf(buf, sizeof buf, " %s %.3g", calibration::kParameterNames[k], c.sigma(k));
    out << (k == 3 || k == 6 ? "\n  " : "") << buf;
  }
  return out.str();
}

nlohmann::json targets_json(const std::optional<Vector9d>& t) {
  if (!t) return nullptr;
  return {{"bias", {(*t)(0), (*t)(1), (*t)(2)}},
          {"scale_error", {(*t)(3), (*t)(4), (*t)(5)}},
          {"nonorthogonality", {{"xy", (*t)(6)}, {"xz", (*t)(7)}, {"yz", (*t)(8)}}}};
}

}  // namespace

void add_plan_design_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string config, out, name = "designed";
    std::vector<std::string> calibrate, match;
    std::optional<double> budget_s, settle_s, acc_noise, gyro_noise;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "plan-design", "design a plan for a stand: shortest to match given plans, or best in a time");
  cmd->add_option("--config", args->config, "standd.toml of the stand")->required();
  cmd->add_option("--calibrate", args->calibrate,
                  "triads to design for: accelerometer,gyroscope (default: those the --match "
                  "plans calibrate, else both)")
      ->delimiter(',')
      ->check(CLI::IsMember({"accelerometer", "gyroscope"}));
  cmd->add_option("--match", args->match,
                  "plans whose every sigma the design must reach, in the shortest time")
      ->delimiter(',');
  cmd->add_option("--budget-s", args->budget_s,
                  "stand time (moves included) the plan must fit in, s")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--settle-s", args->settle_s,
                  "settling time of every step, s (default: the longest of the --match plans, "
                  "else 3)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--name", args->name, "the plan's name (default \"designed\")");
  cmd->add_option("--acc-noise", args->acc_noise,
                  "accelerometer white noise, m/s²/√Hz (default [imu.noise] or 6e-4)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--gyro-noise", args->gyro_noise,
                  "gyroscope white noise, rad/s/√Hz (default [imu.noise] or 8.7e-5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "the plan file to write (TOML)")->required();
  cmd->add_flag("--json", args->json, "print what was designed as JSON");
  cmd->callback([args, &exit_code] {
    const config::StandConfig stand = config::load_stand_config(args->config);
    plans::NoiseDensities noise = plans::noise_densities(stand);
    if (args->acc_noise) noise.acc_mps2_per_rthz = *args->acc_noise;
    if (args->gyro_noise) noise.gyro_radps_per_rthz = *args->gyro_noise;
    if (args->match.empty() && !args->budget_s) {
      std::cerr << "standcal: plan-design needs --match PLAN.toml,… or --budget-s S\n";
      exit_code = 2;
      return;
    }
    const Matched m = read_matched(args->match, stand, noise);

    plans::DesignRequest r;
    r.noise = noise;
    r.name = args->name;
    r.settle_s = args->settle_s.value_or(m.names.empty() ? 3.0 : m.settle_s);
    if (!args->calibrate.empty()) {
      r.accelerometer = std::count(args->calibrate.begin(), args->calibrate.end(), "accelerometer");
      r.gyroscope = std::count(args->calibrate.begin(), args->calibrate.end(), "gyroscope");
    } else if (!m.names.empty()) {
      r.accelerometer = m.acc.has_value();
      r.gyroscope = m.gyro.has_value();
    }
    if (!m.names.empty()) {
      for (auto [wanted, have, triad] :
           {std::tuple{r.accelerometer, m.acc.has_value(), "accelerometer"},
            std::tuple{r.gyroscope, m.gyro.has_value(), "gyroscope"}})
        if (wanted && !have) {
          std::cerr << "standcal: no --match plan calibrates the " << triad
                    << ": nothing to match for it (add such a plan, or leave it out of "
                       "--calibrate)\n";
          exit_code = 2;
          return;
        }
      if (r.accelerometer) r.acc_targets = m.acc;
      if (r.gyroscope) r.gyro_targets = m.gyro;
    }
    r.budget_s = args->budget_s;
    if (r.accelerometer) r.limits.accelerometer = m.acc_limits;
    if (r.gyroscope) r.limits.gyroscope = m.gyro_limits;
    r.description = m.names.empty() ? "designed by standcal plan-design for a time budget"
                                    : "designed by standcal plan-design to match the given plans";

    const auto designed = plans::design_plan(stand, r);
    if (const auto* f = std::get_if<plans::DesignFailure>(&designed)) {
      std::cerr << "standcal: plan-design: " << f->reason << "\n";
      exit_code = 3;
      return;
    }
    const plans::DesignResult& d = std::get<plans::DesignResult>(designed);

    std::ostringstream how;
    how << "Designed by `standcal plan-design` (" << version_line("standcal")
        << ") for the stand of " << args->config << ".\n";
    if (!m.names.empty()) {
      how << "Request: every expected 1σ at most the smallest of the plans";
      for (const auto& n : m.names) how << " \"" << n << "\"";
      how << ", in the least stand time";
      if (r.budget_s) how << " (at most " << *r.budget_s << " s)";
      how << ".\n";
    } else {
      how << "Request: the smallest worst normalised 1σ in " << *r.budget_s
          << " s of stand time.\n";
    }
    how << "Method: minimax-variance exchange and greedy spins over " << d.candidates
        << " candidate steps (docs/plans.md, \"Designing a plan\"); noise "
        << noise.acc_mps2_per_rthz << " m/s²/√Hz, " << noise.gyro_radps_per_rthz << " rad/s/√Hz.\n";
    how << "plan-check expects: " << d.plan.steps.size() << " steps, "
        << static_cast<long>(std::lround(d.duration_s)) << " s of settling and acquisition, "
        << static_cast<long>(std::lround(d.travel.duration_s)) << " s with moves from 0°";
    if (!m.names.empty())
      how << " (the matched plans: " << static_cast<long>(std::lround(m.duration_s)) << " s and "
          << static_cast<long>(std::lround(m.stand_s)) << " s)";
    how << ".\n";
    if (r.accelerometer)
      how << sigma_line("accelerometer", d.check.accelerometer, r.acc_targets) << "\n";
    if (r.gyroscope) how << sigma_line("gyroscope", d.check.gyroscope, r.gyro_targets) << "\n";
    how << "Check it on the stand with: standcal plan-check " << args->out << " --config "
        << args->config;
    const std::string text = plans::plan_to_toml(d.plan, how.str());

    // What is written must be what was designed: read it back as any plan is read.
    const plans::Plan back = plans::parse_plan(text, args->out);
    const auto problems = plans::validate_plan_against_stand(back, stand);
    const auto recheck =
        plans::check_plan(back, config::make_stand_chain(stand), stand.site, noise);
    if (!problems.empty() || !recheck.ok() ||
        recheck.accelerometer.sigma != d.check.accelerometer.sigma ||
        recheck.gyroscope.sigma != d.check.gyroscope.sigma) {
      for (const auto& p : problems) std::cerr << "standcal: " << p.what() << "\n";
      std::cerr << "standcal: plan-design: the written plan does not read back as designed "
                   "(a defect: please report it)\n";
      exit_code = 1;
      return;
    }
    write_file_replacing(args->out, text);

    if (args->json) {
      nlohmann::json j = {
          {"out", args->out},
          {"plan", d.plan.name},
          {"steps", d.plan.steps.size()},
          {"duration_s", d.duration_s},
          {"stand_s", d.travel.duration_s},
          {"worst_normalised_sigma", d.worst_normalised},
          {"candidates", d.candidates},
          {"calibrate", plans::calibrated_triads_json(d.plan)},
          {"accelerometer", plans::triad_check_json(d.check.accelerometer, r.accelerometer)},
          {"gyroscope", plans::triad_check_json(d.check.gyroscope, r.gyroscope)},
          {"targets",
           {{"accelerometer", targets_json(r.acc_targets)},
            {"gyroscope", targets_json(r.gyro_targets)}}}};
      if (!m.names.empty())
        j["matched"] = {{"plans", m.names}, {"duration_s", m.duration_s}, {"stand_s", m.stand_s}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("wrote %s: %zu steps, %.0f s of settling and acquisition, %.0f s with moves\n",
                  args->out.c_str(), d.plan.steps.size(), d.duration_s, d.travel.duration_s);
      if (!m.names.empty())
        std::printf("the matched plans together: %.0f s and %.0f s (%.2f and %.2f of theirs)\n",
                    m.duration_s, m.stand_s, d.duration_s / m.duration_s,
                    d.travel.duration_s / m.stand_s);
      if (r.accelerometer)
        std::printf("%s\n",
                    sigma_line("accelerometer", d.check.accelerometer, r.acc_targets).c_str());
      if (r.gyroscope)
        std::printf("%s\n", sigma_line("gyroscope", d.check.gyroscope, r.gyro_targets).c_str());
    }
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
