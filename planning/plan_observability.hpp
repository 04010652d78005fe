#pragma once
// What a plan can identify on a stand, before anything moves (`standcal plan-check`,
// docs/plans.md, and POST /v1/sessions' 422): rank, condition number, expected 1σ of every
// parameter and the unobservable combinations, per triad, from the scalar regressors of the nominal
// attitudes.
//
// Rows. Accelerometer: every static and prompt step, reference f = A·[0, 0, g].
// Gyroscope: every rate step, reference = table rate + Earth-rate component along the spin
// axis (calibration::rate_step_reference_body_radps); static and prompt steps (Earth rate)
// by the calibration core's rule (calibration/observations.hpp, kResolvedFraction): all of
// them when the plan has no rate steps, else only where the expected σ of the step's mean is
// at most kEarthRateResolvedFraction · Ω (a MEMS gyro cannot resolve Earth rate, a
// navigation-grade one can).
//
// Weighting and units. The scalar observation z = ½(|y|²/|x|² − 1) has σ_z = σ_mean/|x| for
// isotropic white noise, σ_mean = density/√T (T = dwell or the revolutions' duration). With
// θ' = [B/x_ref, e, p] (x_ref: g for the accelerometer, the largest reference rate used for the
// gyroscope) the weighted design row is [x_ref·x̄, |x|·(x̄², cross terms)]/σ_mean, so that
// ObservabilityReport::covariance_unit is Cov(θ') itself and the condition number is that of
// the paper's normalised regressors for rows of equal magnitude and dwell. sigma is reported
// in SI (bias in m/s² or rad/s).

#include <string>
#include <vector>

#include "calibration/observability.hpp"
#include "calibration/reference.hpp"
#include "calibration/stand_chain.hpp"
#include "calibration/triad_estimate.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

// Must equal calibration::kResolvedFraction (calibration/observations.hpp), the core's rule
// for using gyroscope static rows, so that plan-check predicts what the solver will use.
inline constexpr double kEarthRateResolvedFraction = 0.05;

// Defaults of a good MEMS IMU (docs/plans.md), used when [imu.noise] is absent.
struct NoiseDensities {
  double acc_mps2_per_rthz = 6.0e-4;    // ≈ 60 µg/√Hz
  double gyro_radps_per_rthz = 8.7e-5;  // ≈ 0.005 °/s/√Hz
};

struct TriadCheck {
  calibration::Triad triad = calibration::Triad::accelerometer;
  int rows = 0;
  double reference_scale = 0.0;  // x_ref above (m/s² or rad/s)
  calibration::ObservabilityReport report;
  calibration::Vector9d sigma = calibration::Vector9d::Zero();  // SI; 0 where not estimable
  bool fully_observable() const { return report.rank == 9; }
  std::string note;  // why rows were left out, when they were
};

struct PlanCheck {
  TriadCheck accelerometer;
  TriadCheck gyroscope;
  bool calibrate_accelerometer = true, calibrate_gyroscope = true;
  // Both triads the plan calibrates are fully observable.
  bool ok() const {
    return (!calibrate_accelerometer || accelerometer.fully_observable()) &&
           (!calibrate_gyroscope || gyroscope.fully_observable());
  }
};

PlanCheck check_plan(const Plan& plan, const std::vector<NominalStep>& steps,
                     const calibration::Site& site, const NoiseDensities& noise);

// Convenience: nominal_steps, then check_plan.
PlanCheck check_plan(const Plan& plan, const calibration::StandChain& chain,
                     const calibration::Site& site, const NoiseDensities& noise);

}  // namespace calstand::plans
