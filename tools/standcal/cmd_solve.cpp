// standcal solve POSITIONS.csv [--latitude DEG] [--gravity MPS2] [--height M]
//   [--method linear|nonlinear|vector] [--attitude encoder|commanded] [--json OUT] (README.md).
//
// Reads positions.csv (docs/formats.md), calibrates both triads with the core's calibrate() and
// prints a readable table; `--json -` prints the result.json document on stdout instead of the
// table, `--json FILE` writes it (atomically) and still prints the table. Exit 0 when a
// result was produced (even with a triad not identifiable: the document says why), 1 for bad
// input (a LocatedError "FILE:LINE: column: what"), 2 for usage errors.
//
// Decisions beyond the format's basics (docs/formats.md, docs/calibration.md):
//   - g is --gravity if given, else WGS-84 normal gravity at --latitude and --height; with
//     neither --gravity nor --latitude it is standard gravity 9.80665 m/s² and a note on
//     stderr says so (the scale errors then carry the uncertainty of g, up to ±0.3 %);
//   - without --latitude the gyroscope is {"identifiable": false, "reason": …} and
//     "latitude_deg" is null;
//   - a file with one triad's columns only: the other triad is {"identifiable": false,
//     "reason": "no … columns (…)"} and the exit status is still 0;
//   - --attitude commanded with a file that lacks qw_cmd…qz_cmd is bad input (exit 1).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "calibration/calibrate.hpp"
#include "common/located_error.hpp"
#include "formats/positions_csv.hpp"
#include "formats/result_json.hpp"
#include "tools/standcal/commands.hpp"
#include "tools/standcal/heap.hpp"
#include "tools/standcal/input_file.hpp"
#include "tools/standcal/output_file.hpp"

namespace calstand::standcal {

namespace {

constexpr double kStandardGravity_mps2 = 9.80665;

void print_triad(const char* title, const calibration::TriadEstimate& t, const char* bias_unit) {
  if (!t.identifiable) {
    std::printf("%s: not identifiable: %s\n\n", title, t.reason.c_str());
    return;
  }
  // The vector method's rank counts its 12 unknowns (M and B), the scalar fits' their 9.
  std::printf("%s: %d rows, rank %d of %d, condition number %.3g, residual rms %.3g %s\n", title,
              t.rows, t.rank, t.misalignment ? 12 : 9, t.condition_number, t.residual_rms,
              bias_unit);
  std::printf("  sigma from %s\n", t.sigma_from_residuals
                                       ? "the residuals (no per-step noise in the file)"
                                       : "the stated per-step noise (*_std, samples)");
  std::printf("  %-22s %15s %12s  %s\n", "parameter", "estimate", "1 sigma", "unit");
  for (int k = 0; k < 9; ++k) {
    const char* unit = k < 3 ? bias_unit : "-";
    if (t.estimated[k])
      std::printf("  %-22s %15.6e %12.3e  %s\n", calibration::kParameterNames[k], t.theta(k),
                  t.sigma(k), unit);
    else
      std::printf("  %-22s %15s %12s  %s\n", calibration::kParameterNames[k], "unobservable", "-",
                  unit);
  }
  for (const auto& u : t.unobservable) std::printf("  unobservable: %s\n", u.c_str());
  if (t.misalignment) {
    std::printf("  misalignment M (y = (I + M) x + B):\n");
    for (int r = 0; r < 3; ++r)
      std::printf("    [%13.6e %13.6e %13.6e]\n", (*t.misalignment)(r, 0), (*t.misalignment)(r, 1),
                  (*t.misalignment)(r, 2));
  }
  std::printf("  compensation x = C (y - b), b = [%.6e %.6e %.6e] %s, C =\n",
              t.compensation_bias.x(), t.compensation_bias.y(), t.compensation_bias.z(), bias_unit);
  for (int r = 0; r < 3; ++r)
    std::printf("    [%13.9f %13.9f %13.9f]\n", t.compensation_matrix(r, 0),
                t.compensation_matrix(r, 1), t.compensation_matrix(r, 2));
  if (t.outlier_rows.empty()) {
    std::printf("  flagged rows: none\n");
  } else {
    std::printf("  flagged rows (residual does not fit; repeat these steps):");
    for (int i : t.outlier_rows) std::printf(" %d", i);
    std::printf("\n");
  }
  std::printf("\n");
}

// The heap a solve of positions.csv `text` will touch, populated up front (heap.hpp).
// Measured: it peaks at ~850 bytes a line (1,000 positions: 2.85 bytes a byte of the file,
// fewer digits would raise that). A page populated is far cheaper than one faulted in later
// (heap.hpp has the figures), so a little over what is needed.
void reserve_solve_heap(std::string_view text) {
  reserve_heap(formats::line_count(text) * 900 + (64u << 10));
}

}  // namespace

void add_solve_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string positions, json_out;
    std::optional<double> latitude_deg, gravity_mps2;
    double height_m = 0.0;
    std::string method = "nonlinear", attitude = "encoder";
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("solve", "calibrate both triads from positions.csv");
  cmd->add_option("positions", args->positions, "positions.csv (docs/formats.md)")->required();
  cmd->add_option("--latitude", args->latitude_deg,
                  "site latitude, degrees (needed for the gyroscope's Earth-rate reference)")
      ->check(CLI::Range(-90.0, 90.0));
  cmd->add_option("--gravity", args->gravity_mps2,
                  "local gravity, m/s² (default: WGS-84 normal gravity at --latitude, --height)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--height", args->height_m, "site height above the ellipsoid, m (default 0)")
      ->check(CLI::Range(-1000.0, 10000.0));
  cmd->add_option("--method", args->method, "linear | nonlinear (default) | vector")
      ->check(CLI::IsMember({"linear", "nonlinear", "vector"}));
  cmd->add_option("--attitude", args->attitude,
                  "which attitude the regressors use: encoder (default) | commanded")
      ->check(CLI::IsMember({"encoder", "commanded"}));
  cmd->add_option("--json", args->json_out, "write result.json here ('-' for stdout)");
  cmd->callback([args, &exit_code] {
    const bool commanded = args->attitude == "commanded";
    formats::PositionsCsvOptions csv_options;
    csv_options.require_commanded_attitude = commanded;
    const MappedTextFile file(args->positions);
    reserve_solve_heap(file.text());
    const calibration::Positions positions =
        formats::parse_positions_csv(file.text(), args->positions, csv_options);

    calibration::SolveOptions options;
    options.method = args->method == "linear"   ? calibration::Method::linear
                     : args->method == "vector" ? calibration::Method::vector
                                                : calibration::Method::nonlinear;
    options.angles =
        commanded ? calibration::AttitudeSource::commanded : calibration::AttitudeSource::encoder;
    options.latitude_known = args->latitude_deg.has_value();
    options.site.latitude_deg = args->latitude_deg.value_or(0.0);
    options.site.height_m = args->height_m;
    options.site.gravity_mps2 = args->gravity_mps2;
    if (!args->gravity_mps2 && !args->latitude_deg) {
      options.site.gravity_mps2 = kStandardGravity_mps2;
      bool gyro = false;
      for (const auto& p : positions) gyro |= p.has_gyro;
      std::cerr << "standcal solve: neither --gravity nor --latitude given: g = 9.80665 m/s² "
                   "(standard gravity)"
                << (gyro ? "; the gyroscope needs --latitude\n" : "\n");
    }

    const calibration::CalibrationResult result = calibration::calibrate(positions, options);
    const nlohmann::json doc = formats::to_json(result);

    if (args->json_out == "-") {
      std::cout << doc.dump(2) << "\n";
    } else {
      if (!args->json_out.empty()) write_file_replacing(args->json_out, doc.dump(2) + "\n");
      int n_rate = 0;
      for (const auto& p : positions) n_rate += p.kind == calibration::StepKind::rate_step;
      std::printf("%s: %zu positions (%zu static, %d rate); method %s, %s angles\n",
                  args->positions.c_str(), positions.size(),
                  positions.size() - static_cast<std::size_t>(n_rate), n_rate,
                  formats::method_name(result.method), formats::angles_name(result.angles));
      if (result.latitude_known)
        std::printf("site: latitude %.6f deg, g = %.6f m/s²\n\n", result.latitude_deg,
                    result.gravity_mps2);
      else
        std::printf("site: latitude not given, g = %.6f m/s²\n\n", result.gravity_mps2);
      print_triad("accelerometer", result.accelerometer, "m/s²");
      print_triad("gyroscope", result.gyroscope, "rad/s");
      std::printf(
          "units: bias m/s² (acc), rad/s (gyro); scale error and nonorthogonality dimensionless\n");
    }
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
