#include "planning/sensitivity_study.hpp"

#include <Eigen/SVD>
#include <array>
#include <stdexcept>

#include "calibration/observability.hpp"
#include "calibration/scalar_regressors.hpp"
#include "planning/nominal_steps.hpp"

namespace calstand::plans {

double plan_reference_rate_radps(const Plan& plan, const calibration::StandChain& chain,
                                 const calibration::Site& site) {
  double r = 0.0;
  for (const NominalStep& n : nominal_steps(plan, chain))
    if (n.kind == StepKind::rate_step)
      r = std::max(
          r, calibration::rate_step_reference_body_radps(n.A, n.spin_body_radps, site.latitude_deg)
                 .norm());
  return r > 0 ? r : calibration::kEarthRate_radps;
}

namespace {

// The paper's linear scalar estimate (eq. 3–4) exactly as printed: unweighted least squares
// of ½(|y|²/|x|² − 1) on the rows [x̄·r0/|x|, x̄², ȳ², z̄², x̄ȳ, x̄z̄, ȳz̄] with θ = [B/r0, e, p]
// (all |x| = r0 for the accelerometer: the paper's G). Solved by SVD with the rank
// threshold of calibration/observability.hpp; directions it cannot resolve are not
// estimated. Deliberately not calibration::calibrate's linear method, which adds a
// second-order correction pass the paper does not have.
struct Estimate {
  calibration::Vector9d theta = calibration::Vector9d::Zero();  // SI (bias in m/s², rad/s)
  std::array<bool, 9> estimated{};
};

Estimate paper_linear(const std::vector<Eigen::Vector3d>& x,
                      const std::vector<Eigen::Vector3d>& y) {
  Estimate out;
  if (x.empty()) return out;
  double r0 = 0;
  for (const auto& v : x) r0 = std::max(r0, v.norm());
  Eigen::MatrixXd J(x.size(), 9);
  Eigen::VectorXd u(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double r = x[i].norm();
    J.row(i) = calibration::scalar_regressor_row(x[i] / r);
    J.row(i).head<3>() *= r0 / r;
    u(i) = calibration::scalar_observation(y[i], r);
  }
  const calibration::ObservabilityReport rep = calibration::analyse_observability(J);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(calibration::kRelativeRankThreshold);
  out.theta = svd.solve(u);
  out.theta.head<3>() *= r0;
  out.estimated = rep.estimable;
  return out;
}

// Rows of one triad as a solver that knows only `which` angles would build them: the
// accelerometer from static rows, the gyroscope from rate rows if the plan has any (the
// table rate about the spin axis those angles give, plus Earth rate along it), else from
// static rows at Earth rate (the paper's case).
void triad_rows(const std::vector<NominalStep>& steps, const calibration::Positions& positions,
                const calibration::StandChain& chain, const std::vector<double>& offsets_deg,
                bool use_true_angles, const calibration::Site& site, calibration::Triad triad,
                std::vector<Eigen::Vector3d>& x, std::vector<Eigen::Vector3d>& y) {
  const double g = calibration::site_gravity_mps2(site);
  const Eigen::Vector3d omega_enu = calibration::earth_rate_enu_radps(site.latitude_deg);
  bool has_rate = false;
  for (const auto& n : steps) has_rate = has_rate || n.kind == StepKind::rate_step;
  for (size_t i = 0; i < steps.size(); ++i) {
    const NominalStep& n = steps[i];
    const calibration::StandChain c =
        n.remount_ek_deg ? chain.with_mount(*n.remount_ek_deg) : chain;
    std::vector<double> deg = n.angles_deg;
    if (use_true_angles)
      for (size_t k = 0; k < deg.size(); ++k) deg[k] += offsets_deg[k];
    const Eigen::Matrix3d A = c.dcm(deg);
    const bool rate = n.kind == StepKind::rate_step;
    if (triad == calibration::Triad::accelerometer) {
      if (rate) continue;
      x.push_back(A * Eigen::Vector3d(0, 0, g));
      y.push_back(positions[i].acc_mean_mps2);
    } else {
      if (rate != has_rate) continue;
      x.push_back(
          rate ? calibration::rate_step_reference_body_radps(
                     A, c.spin_axis_body(deg, n.rate_axis) * (n.rate_dps * calibration::kDegToRad),
                     site.latitude_deg)
               : Eigen::Vector3d(A * omega_enu));
      y.push_back(positions[i].gyro_mean_radps);
    }
  }
}

}  // namespace

std::vector<SensitivityPoint> run_sensitivity(const Plan& plan,
                                              const calibration::StandChain& chain,
                                              const ImuTruth& truth,
                                              const SensitivityOptions& options) {
  if (options.axis >= chain.axis_count())
    throw std::invalid_argument("no stand axis #" + std::to_string(options.axis));
  const std::vector<NominalStep> steps = nominal_steps(plan, chain);
  std::vector<SensitivityPoint> out;
  for (double delta : options.deltas_arcsec) {
    std::vector<double> offsets(chain.axis_count(), 0.0);
    for (int k = 0; k < chain.axis_count(); ++k)
      if (options.axis < 0 || options.axis == k) offsets[k] = delta / 3600.0;
    const calibration::Positions positions =
        synthetic_positions(steps, chain, offsets, truth, options.site);

    for (const auto triad : {calibration::Triad::accelerometer, calibration::Triad::gyroscope}) {
      std::vector<Eigen::Vector3d> xc, yc, xe, ye;
      triad_rows(steps, positions, chain, offsets, false, options.site, triad, xc, yc);
      triad_rows(steps, positions, chain, offsets, true, options.site, triad, xe, ye);
      const Estimate c = paper_linear(xc, yc);
      const Estimate e = paper_linear(xe, ye);
      const bool acc = triad == calibration::Triad::accelerometer;
      const calibration::Vector9d t =
          (acc ? truth.accelerometer : truth.gyroscope).scalar_parameters();
      for (int k = 0; k < 9; ++k) {
        SensitivityPoint p;
        p.delta_arcsec = delta;
        p.triad = triad;
        p.parameter = k;
        p.truth = t(k);
        p.estimated = c.estimated[k] && e.estimated[k] && t(k) != 0.0;
        if (p.estimated) {
          p.estimate_commanded = c.theta(k);
          p.estimate_encoder = e.theta(k);
          p.relative_error_commanded = (c.theta(k) - t(k)) / t(k);
          p.relative_error_encoder = (e.theta(k) - t(k)) / t(k);
        }
        out.push_back(p);
      }
    }
  }
  return out;
}

}  // namespace calstand::plans
