#include "calibration/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "calibration/linear_scalar.hpp"
#include "calibration/nonlinear_scalar.hpp"
#include "calibration/observations.hpp"
#include "calibration/vector_fit.hpp"

namespace calstand::calibration {

namespace {

TriadEstimate not_identifiable(std::string reason) {
  TriadEstimate t;
  t.identifiable = false;
  t.reason = std::move(reason);
  return t;
}

TriadEstimate solve_rows(const std::vector<Observation>& rows, Method method) {
  switch (method) {
    case Method::linear:
      return solve_linear(rows);
    case Method::nonlinear:
      return solve_nonlinear(rows);
    case Method::vector:
      return solve_vector(rows);
  }
  return not_identifiable("unknown method");
}

// One gross outlier pulls the fit towards itself and makes good rows look bad too. So the
// rows that do not fit are found one at a time: drop the worst flagged row, refit on the
// rest, repeat while the refit still flags a row. The estimate reported is the one from all
// rows (the data as given); outlier_rows lists the dropped ones, for the operator or the
// daemon to repeat those steps.
TriadEstimate solve_flagging_outliers(const std::vector<Observation>& all_rows, Method method) {
  TriadEstimate all = solve_rows(all_rows, method);
  if (!all.identifiable || all.outlier_rows.empty()) return all;
  std::vector<Observation> rows = all_rows;
  std::vector<int> flagged;
  TriadEstimate fit = all;
  while (fit.identifiable && !fit.outlier_rows.empty() && !fit.studentized_residuals.empty()) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < fit.studentized_residuals.size(); ++i)
      if (std::abs(fit.studentized_residuals[i]) > std::abs(fit.studentized_residuals[worst]))
        worst = i;
    // By position: a fit may have used a subset of the rows (nonlinear_scalar.hpp).
    const int position = fit.row_positions[worst];
    flagged.push_back(position);
    const auto it = std::find_if(rows.begin(), rows.end(), [&](const Observation& o) {
      return o.position_index == position;
    });
    if (it == rows.end()) break;
    rows.erase(it);
    fit = solve_rows(rows, method);
  }
  all.outlier_rows = flagged;
  return all;
}

}  // namespace

TriadEstimate calibrate_triad(const Positions& positions, const SolveOptions& options,
                              Triad triad) {
  const bool gyro = triad == Triad::gyroscope;
  bool held = false;
  for (const auto& p : positions) held |= gyro ? p.has_gyro : p.has_acc;
  if (!held)
    return not_identifiable(gyro ? "no gyroscope columns (gyro_x, gyro_y, gyro_z)"
                                 : "no accelerometer columns (acc_x, acc_y, acc_z)");
  const bool scalar = options.method != Method::vector;
  TriadRows rows;
  try {
    rows = build_observations(positions, options, triad, scalar);
  } catch (const std::invalid_argument& e) {
    return not_identifiable(e.what());
  }
  if (rows.rows.empty()) return not_identifiable(rows.reason);
  for (const auto& o : rows.rows)
    if (o.x.norm() == 0.0) return not_identifiable("a reference vector of zero length");
  return solve_flagging_outliers(rows.rows, options.method);
}

CalibrationResult calibrate(const Positions& positions, const SolveOptions& options) {
  CalibrationResult r;
  r.method = options.method;
  r.angles = options.angles;
  r.latitude_deg = options.site.latitude_deg;
  r.latitude_known = options.latitude_known;
  r.gravity_mps2 = site_gravity_mps2(options.site);
  r.accelerometer = calibrate_triad(positions, options, Triad::accelerometer);
  r.gyroscope = calibrate_triad(positions, options, Triad::gyroscope);
  return r;
}

}  // namespace calstand::calibration
