#include "planning/plan_observability.hpp"

#include <cmath>
#include <iterator>

#include "calibration/nonlinear_scalar.hpp"
#include "calibration/observations.hpp"

namespace calstand::plans {

namespace {

// A noise-free row as the solver would read it from the file: y = x, the stated covariance of
// the mean σ²·I.
calibration::Observation row(calibration::StepKind kind, const Eigen::Vector3d& x,
                             double sigma_mean) {
  calibration::Observation o;
  o.kind = kind;
  o.x = x;
  o.y = x;
  o.cov_y = Eigen::Matrix3d::Identity() * (sigma_mean * sigma_mean);
  return o;
}

TriadCheck analyse(calibration::Triad triad, std::vector<calibration::Observation> rows) {
  TriadCheck c;
  c.triad = triad;
  const calibration::NonlinearPrediction fit =
      calibration::predict_nonlinear(calibration::scalar_fit_rows(std::move(rows), triad));
  c.rows = static_cast<int>(fit.rows.size());
  c.second_order_share = fit.second_order_share;
  c.squared_rows_left_out = fit.squared_rows_left_out;
  c.reference_scale = fit.rows.empty() ? 1.0 : fit.r0;
  if (fit.rows.empty()) {
    c.report.unobservable.assign(std::begin(calibration::kParameterNames),
                                 std::end(calibration::kParameterNames));
    return c;
  }
  c.report = calibration::analyse_observability(fit.J_w);
  // What the solver reports: the first-order covariance plus the squared rows' second-order
  // term (calibration/scalar_report.cpp); both are zero along what is not estimable.
  c.report.covariance_unit += fit.extra_covariance;
  for (int k = 0; k < 9; ++k) {
    if (!c.report.estimable[k]) continue;
    c.sigma(k) = std::sqrt(std::max(0.0, c.report.covariance_unit(k, k))) *
                 (k < 3 ? c.reference_scale : 1.0);
  }
  int squared = 0;
  for (const auto& o : fit.rows) squared += o.residual == calibration::NormResidual::squared;
  if (fit.squared_rows_left_out > 0)
    c.note = std::to_string(fit.squared_rows_left_out) +
             " static step(s) left out: their noise of the mean is a large part of Earth rate "
             "and the rate steps leave the bias too uncertain for the squared-norm residual "
             "(its second-order terms exceed 10 % of a variance, docs/calibration.md §5)";
  else if (squared > 0)
    c.note = std::to_string(squared) +
             " static step(s) through the squared-norm residual: their noise of the mean "
             "exceeds 5 % of Earth rate (docs/calibration.md §5)";
  return c;
}

}  // namespace

PlanCheck check_plan(const Plan& plan, const std::vector<NominalStep>& steps,
                     const calibration::Site& site, const NoiseDensities& noise) {
  using calibration::StepKind;
  const double g = calibration::site_gravity_mps2(site);
  const Eigen::Vector3d omega_enu = calibration::earth_rate_enu_radps(site.latitude_deg);
  std::vector<calibration::Observation> acc, gyro;
  for (const NominalStep& n : steps) {
    const double root_t = std::sqrt(n.dwell_s);
    const double sigma_gyro = noise.gyro_radps_per_rthz / root_t;
    if (n.kind == plans::StepKind::rate_step) {
      gyro.push_back(row(
          StepKind::rate_step,
          calibration::rate_step_reference_body_radps(n.A, n.spin_body_radps, site.latitude_deg),
          sigma_gyro));
      continue;
    }
    acc.push_back(row(StepKind::static_step, n.A * Eigen::Vector3d(0, 0, g),
                      noise.acc_mps2_per_rthz / root_t));
    gyro.push_back(row(StepKind::static_step, n.A * omega_enu, sigma_gyro));
  }
  PlanCheck out;
  out.calibrate_accelerometer = plan.calibrate_accelerometer;
  out.calibrate_gyroscope = plan.calibrate_gyroscope;
  const bool no_acc_rows = acc.empty(), no_gyro_rows = gyro.empty();
  out.accelerometer = analyse(calibration::Triad::accelerometer, std::move(acc));
  out.gyroscope = analyse(calibration::Triad::gyroscope, std::move(gyro));
  if (no_acc_rows) out.accelerometer.note = "no static or prompt steps";
  if (no_gyro_rows) out.gyroscope.note = "no rate steps";
  return out;
}

PlanCheck check_plan(const Plan& plan, const calibration::StandChain& chain,
                     const calibration::Site& site, const NoiseDensities& noise) {
  return check_plan(plan, nominal_steps(plan, chain), site, noise);
}

}  // namespace calstand::plans
