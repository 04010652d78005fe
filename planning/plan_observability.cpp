#include "planning/plan_observability.hpp"

#include <cmath>

#include "calibration/scalar_regressors.hpp"

namespace calstand::plans {

namespace {

struct Row {
  Eigen::Vector3d x;  // reference vector, body axes
  double sigma_mean;  // σ of the measured mean, per axis
};

TriadCheck analyse(calibration::Triad triad, const std::vector<Row>& rows, double x_ref) {
  TriadCheck c;
  c.triad = triad;
  c.rows = static_cast<int>(rows.size());
  c.reference_scale = x_ref;
  Eigen::MatrixXd J(rows.size(), 9);
  for (size_t i = 0; i < rows.size(); ++i) {
    const double r = rows[i].x.norm();
    Eigen::Matrix<double, 1, 9> row = calibration::scalar_regressor_row(rows[i].x / r);
    row.head<3>() *= x_ref;
    row.tail<6>() *= r;
    J.row(i) = row / rows[i].sigma_mean;
  }
  c.report = calibration::analyse_observability(J);
  for (int k = 0; k < 9; ++k) {
    if (!c.report.estimable[k]) continue;
    c.sigma(k) = std::sqrt(std::max(0.0, c.report.covariance_unit(k, k))) * (k < 3 ? x_ref : 1.0);
  }
  if (rows.empty()) {
    c.report.unobservable.clear();
    for (const char* n : calibration::kParameterNames) c.report.unobservable.push_back(n);
  }
  return c;
}

}  // namespace

PlanCheck check_plan(const Plan& plan, const std::vector<NominalStep>& steps,
                     const calibration::Site& site, const NoiseDensities& noise) {
  const double g = calibration::site_gravity_mps2(site);
  const Eigen::Vector3d omega_enu = calibration::earth_rate_enu_radps(site.latitude_deg);
  std::vector<Row> acc, gyro;
  int statics_left_out = 0;
  double gyro_ref = 0.0;
  bool has_rate_steps = false;
  for (const NominalStep& n : steps)
    has_rate_steps = has_rate_steps || n.kind == StepKind::rate_step;
  for (const NominalStep& n : steps) {
    const double root_t = std::sqrt(n.dwell_s);
    if (n.kind == StepKind::rate_step) {
      const Eigen::Vector3d x =
          calibration::rate_step_reference_body_radps(n.A, n.spin_body_radps, site.latitude_deg);
      gyro.push_back({x, noise.gyro_radps_per_rthz / root_t});
      gyro_ref = std::max(gyro_ref, x.norm());
      continue;
    }
    acc.push_back({n.A * Eigen::Vector3d(0, 0, g), noise.acc_mps2_per_rthz / root_t});
    const double sigma = noise.gyro_radps_per_rthz / root_t;
    if (!has_rate_steps || sigma <= kEarthRateResolvedFraction * calibration::kEarthRate_radps) {
      const Eigen::Vector3d x = n.A * omega_enu;
      gyro.push_back({x, sigma});
      gyro_ref = std::max(gyro_ref, x.norm());
    } else {
      ++statics_left_out;
    }
  }
  PlanCheck out;
  out.calibrate_accelerometer = plan.calibrate_accelerometer;
  out.calibrate_gyroscope = plan.calibrate_gyroscope;
  out.accelerometer = analyse(calibration::Triad::accelerometer, acc, g);
  out.gyroscope = analyse(calibration::Triad::gyroscope, gyro, gyro_ref > 0 ? gyro_ref : 1.0);
  if (statics_left_out > 0)
    out.gyroscope.note = std::to_string(statics_left_out) +
                         " static step(s) left out: the gyroscope's expected noise of the mean "
                         "exceeds 5 % of Earth rate there";
  if (acc.empty()) out.accelerometer.note = "no static or prompt steps";
  if (gyro.empty() && out.gyroscope.note.empty()) out.gyroscope.note = "no rate steps";
  return out;
}

PlanCheck check_plan(const Plan& plan, const calibration::StandChain& chain,
                     const calibration::Site& site, const NoiseDensities& noise) {
  return check_plan(plan, nominal_steps(plan, chain), site, noise);
}

}  // namespace calstand::plans
