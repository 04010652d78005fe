#include "plans/sensitivity_study.hpp"

#include <stdexcept>

#include "calibration/calibrate.hpp"
#include "plans/nominal_steps.hpp"

namespace calstand::plans {

double plan_reference_rate_radps(const Plan& plan, const calibration::StandChain& chain,
                                 const calibration::Site& site) {
  double r = 0.0;
  for (const NominalStep& n : nominal_steps(plan, chain))
    if (n.kind == StepKind::rate_step)
      r = std::max(r, calibration::rate_step_reference_body_radps(n.A, n.spin_body_radps,
                                                                  site.latitude_deg)
                          .norm());
  return r > 0 ? r : calibration::kEarthRate_radps;
}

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

    calibration::SolveOptions solve;
    solve.method = calibration::Method::linear;  // the paper's eq. 3–4
    solve.site = options.site;
    solve.latitude_known = true;
    solve.angles = calibration::AttitudeSource::commanded;
    const calibration::CalibrationResult commanded = calibration::calibrate(positions, solve);
    solve.angles = calibration::AttitudeSource::encoder;
    const calibration::CalibrationResult encoder = calibration::calibrate(positions, solve);

    for (const auto triad : {calibration::Triad::accelerometer, calibration::Triad::gyroscope}) {
      const bool acc = triad == calibration::Triad::accelerometer;
      const calibration::TriadEstimate& c = acc ? commanded.accelerometer : commanded.gyroscope;
      const calibration::TriadEstimate& e = acc ? encoder.accelerometer : encoder.gyroscope;
      const calibration::Vector9d t = (acc ? truth.accelerometer : truth.gyroscope).theta();
      for (int k = 0; k < 9; ++k) {
        SensitivityPoint p;
        p.delta_arcsec = delta;
        p.triad = triad;
        p.parameter = k;
        p.truth = t(k);
        p.estimated = c.identifiable && e.identifiable && c.estimated[k] && e.estimated[k] &&
                      t(k) != 0.0;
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
