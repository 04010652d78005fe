#pragma once
// What a plan can identify on a stand, before anything moves (`standcal plan-check`,
// docs/plans.md, and POST /v1/sessions' 422): rank, condition number, expected 1σ of every
// parameter and the unobservable combinations, per triad, from the scalar regressors of the nominal
// attitudes.
//
// Rows. Accelerometer: every static and prompt step, reference f = A·[0, 0, g].
// Gyroscope: every rate step, reference = table rate + Earth-rate component along the spin
// axis (calibration::rate_step_reference_body_radps), and every static and prompt step at
// Earth rate. Each row states its expected noise of the mean, σ_mean = density/√T per axis
// (T = dwell or the revolutions' duration), as a session's positions.csv does, and the
// prediction is the calibration core's own for the default (nonlinear) method: its choice of
// rows and residuals (calibration::scalar_fit_rows — a MEMS gyroscope's static rows, whose
// σ_mean exceeds 5 % of Earth rate, enter through the squared-norm residual) and its weighted
// design and second-order covariance at the truth (calibration::predict_nonlinear, which also
// leaves the squared rows out where the solver's second-order limit would). No rule is copied
// here, so plan-check and the solver cannot drift apart (docs/calibration.md §5).
//
// Weighting and units. The design is the nonlinear fit's Jacobian at P = I, B = 0 in its
// scaled parameters θ' = [B/x_ref, e, p] (x_ref = the largest reference of the rows used: g
// for the accelerometer, the largest rate for the gyroscope): a norm row is
// −[x_ref·x̄, |x|·(x̄², cross terms)]/σ_mean — the paper's normalised regressors for rows of
// equal magnitude and dwell — and a squared row the same over σ_mean·√(1 + 1.5 σ_mean²/|x|²),
// the squared residual's efficiency. ObservabilityReport::covariance_unit is Cov(θ') as the
// solver reports it (first order plus the squared rows' second-order term); sigma is in SI
// (bias in m/s² or rad/s).

#include <string>
#include <vector>

#include "calibration/observability.hpp"
#include "calibration/reference.hpp"
#include "calibration/stand_chain.hpp"
#include "calibration/triad_estimate.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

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
  std::string note;  // how static rows enter, or why they were left out
  // calibration::NonlinearPrediction::second_order_share: how near the squared rows are to
  // being left out (at 0.1).
  double second_order_share = 0.0;
  int squared_rows_left_out = 0;  // static rows the core leaves out by that limit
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
