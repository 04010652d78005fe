// standcal sensitivity --plan PLAN.toml --config standd.toml [--truth params.json]
//   [--max-arcsec N] [--step-arcsec N] [--axis NAME|all] [--csv OUT] [--svg OUT]
// The paper's Fig. 1–2 study (planning/sensitivity_study.hpp): relative error of each linear
// scalar estimate against the stand-angle error Δ, with commanded and with encoder angles.
// CSV (docs/plans.md) on --csv or stdout; --svg draws the 9 parameters per triad
// (tools/standcal/svg_plot.hpp).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/located_error.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "planning/sensitivity_study.hpp"
#include "tools/standcal/commands.hpp"
#include "tools/standcal/output_file.hpp"
#include "tools/standcal/plan_for_stand.hpp"
#include "tools/standcal/svg_plot.hpp"

namespace calstand::standcal {

namespace {

const char* triad_name(calibration::Triad t) {
  return t == calibration::Triad::accelerometer ? "accelerometer" : "gyroscope";
}

// A result.json-shaped truth: {"accelerometer": {"bias": [3], "scale_error": [3],
// "nonorthogonality": {"xy", "xz", "yz"}, optional "misalignment": [[3],[3],[3]]}, "gyroscope": …}.
// Without "misalignment" M is taken symmetric (δ_jk = δ_kj = p_jk/2): the scalar method sees
// only the pairs. A triad left out keeps the paper's values.
void read_truth_triad(const nlohmann::json& j, const std::string& path, const std::string& triad,
                      plans::TriadTruth& t) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw LocatedError(path, 0, triad + "." + key, what);
  };
  auto vec3 = [&](const nlohmann::json& v, const std::string& key) {
    if (!v.is_array() || v.size() != 3) fail(key, "expected an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(key, "expected numbers");
      out(i) = v[i].get<double>();
    }
    return out;
  };
  if (!j.is_object()) fail("", "expected an object");
  if (j.contains("bias")) t.B = vec3(j["bias"], "bias");
  if (j.contains("misalignment")) {
    const auto& m = j["misalignment"];
    if (!m.is_array() || m.size() != 3) fail("misalignment", "expected 3 rows of 3 numbers");
    for (int r = 0; r < 3; ++r) t.M.row(r) = vec3(m[r], "misalignment").transpose();
    return;
  }
  if (j.contains("scale_error")) t.M.diagonal() = vec3(j["scale_error"], "scale_error");
  if (j.contains("nonorthogonality")) {
    const auto& n = j["nonorthogonality"];
    const std::pair<const char*, std::pair<int, int>> pairs[] = {
        {"xy", {0, 1}}, {"xz", {0, 2}}, {"yz", {1, 2}}};
    for (const auto& [name, rc] : pairs) {
      if (!n.contains(name) || !n[name].is_number())
        fail(std::string("nonorthogonality.") + name, "expected a number");
      t.M(rc.first, rc.second) = t.M(rc.second, rc.first) = n[name].get<double>() / 2.0;
    }
  }
}

plans::ImuTruth read_truth(const std::string& path, plans::ImuTruth truth) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(config::read_text_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw LocatedError(path, 0, "", std::string("not JSON: ") + e.what());
  }
  for (const char* triad : {"accelerometer", "gyroscope"}) {
    if (!j.contains(triad)) continue;
    read_truth_triad(j[triad], path, triad,
                     std::string(triad) == "accelerometer" ? truth.accelerometer : truth.gyroscope);
  }
  return truth;
}

void write_csv(std::ostream& out, const std::vector<plans::SensitivityPoint>& points) {
  out << "delta_arcsec,triad,parameter,relative_error_commanded,relative_error_encoder\n";
  char line[256];
  for (const auto& p : points) {
    if (!p.estimated) continue;
    std::snprintf(line, sizeof line, "%.10g,%s,%s,%.10e,%.10e\n", p.delta_arcsec,
                  triad_name(p.triad), calibration::kParameterNames[p.parameter],
                  p.relative_error_commanded, p.relative_error_encoder);
    out << line;
  }
}

// Two panels (accelerometer, gyroscope), |relative error| on a log axis against Δ: one colour
// per parameter, solid with commanded angles and dashed with encoder angles, so that every
// (colour, dash) pair names one series (tools/standcal/svg_plot.hpp).
void write_svg(const std::string& svg_path, const std::vector<plans::SensitivityPoint>& points,
               const std::string& title) {
  svg::Figure fig;
  fig.title = title;
  for (const auto triad : {calibration::Triad::accelerometer, calibration::Triad::gyroscope}) {
    svg::Panel panel;
    panel.title = triad_name(triad);
    panel.x_label = "stand angle error Δ (arcsec)";
    panel.y_label = "|relative error|";
    for (int k = 0; k < 9; ++k) {
      const std::string colour = svg::kPalette[k];
      svg::Series commanded{std::string(calibration::kParameterNames[k]) + ", commanded",
                            {colour, "", 1.6, true, svg::Marker::circle}};
      svg::Series encoder{std::string(calibration::kParameterNames[k]) + ", encoder",
                          {colour, "6,4", 1.4, true, svg::Marker::none}};
      for (const auto& p : points) {
        if (p.triad != triad || p.parameter != k || !p.estimated) continue;
        commanded.x.push_back(p.delta_arcsec);
        commanded.y.push_back(std::abs(p.relative_error_commanded));
        encoder.x.push_back(p.delta_arcsec);
        encoder.y.push_back(std::abs(p.relative_error_encoder));
      }
      if (commanded.x.empty()) continue;
      panel.legend.push_back({calibration::kParameterNames[k], {colour, "", 1.6}, false});
      panel.series.push_back(std::move(commanded));
      panel.series.push_back(std::move(encoder));
    }
    panel.legend.push_back({"commanded angles (solid)", {"#444444", "", 1.6}, false});
    panel.legend.push_back({"encoder angles (dashed)", {"#444444", "6,4", 1.4}, false});
    fig.panels.push_back(std::move(panel));
  }
  write_file_replacing(svg_path, svg::render(fig));
}

}  // namespace

void add_sensitivity_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string plan, config, truth, axis = "all", csv, svg;
    double max_arcsec = 60.0, step_arcsec = 5.0;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "sensitivity", "estimate error against stand-angle error, commanded vs encoder angles");
  cmd->add_option("--plan", args->plan, "plan file (TOML)")->required();
  cmd->add_option("--config", args->config, "standd.toml of the stand")->required();
  cmd->add_option("--truth", args->truth,
                  "IMU truth in result.json's keys (default: the paper's input values)");
  cmd->add_option("--max-arcsec", args->max_arcsec, "largest Δ (default 60)");
  cmd->add_option("--step-arcsec", args->step_arcsec, "Δ step (default 5)");
  cmd->add_option("--axis", args->axis,
                  "the axis whose angle is off, or all (default, the paper's)");
  cmd->add_option("--csv", args->csv, "CSV output file (default: stdout)");
  cmd->add_option("--svg", args->svg, "SVG plot of |relative error| of the 9 parameters per triad");
  cmd->callback([args, &exit_code] {
    if (!(args->step_arcsec > 0) || !(args->max_arcsec >= 0) ||
        args->max_arcsec / args->step_arcsec > 100000) {
      std::cerr << "standcal sensitivity: need --step-arcsec > 0, --max-arcsec >= 0 and at most "
                   "100000 steps\n";
      exit_code = 2;
      return;
    }
    const auto input = load_plan_for_stand(args->plan, args->config);
    if (!input) {
      exit_code = 1;
      return;
    }
    const config::StandConfig& stand = input->stand;
    const plans::Plan& plan = input->plan;
    const calibration::StandChain chain = config::make_stand_chain(stand);
    plans::SensitivityOptions options;
    options.site = stand.site;
    if (args->axis != "all") {
      options.axis = chain.axis_index(args->axis);
      if (options.axis < 0) {
        std::cerr << "standcal sensitivity: --axis " << args->axis
                  << ": the stand has no such axis\n";
        exit_code = 2;
        return;
      }
    }
    for (int i = 0; i * args->step_arcsec <= args->max_arcsec * (1 + 1e-12); ++i)
      options.deltas_arcsec.push_back(i * args->step_arcsec);

    plans::ImuTruth truth =
        plans::paper_truth(calibration::site_gravity_mps2(stand.site),
                           plans::plan_reference_rate_radps(plan, chain, stand.site));
    if (!args->truth.empty()) truth = read_truth(args->truth, truth);

    const auto points = plans::run_sensitivity(plan, chain, truth, options);
    for (const auto triad : {calibration::Triad::accelerometer, calibration::Triad::gyroscope}) {
      std::string left_out;
      for (const auto& p : points)
        if (p.delta_arcsec == 0.0 && p.triad == triad && !p.estimated)
          left_out +=
              std::string(left_out.empty() ? "" : ", ") + calibration::kParameterNames[p.parameter];
      if (!left_out.empty())
        std::cerr << "standcal sensitivity: " << triad_name(triad)
                  << ": not estimated by this plan (or zero in the truth), left out: " << left_out
                  << "\n";
    }
    if (args->csv.empty()) {
      write_csv(std::cout, points);
    } else {
      std::ofstream out(args->csv);
      if (!out) throw LocatedError(args->csv, 0, "", "cannot write the file");
      write_csv(out, points);
    }
    if (!args->svg.empty())
      write_svg(
          args->svg, points,
          "plan " + plan.name + ", Δ on " + (args->axis == "all" ? "every axis" : args->axis));
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
