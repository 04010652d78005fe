#pragma once
// From positions to the rows one triad is fitted to: a measured mean y and the reference x
// it should equal (in body axes), with the covariance of the mean when the file states it.
//
// Reference vectors (docs/calibration.md, docs/formats.md), A the attitude chosen by
// SolveOptions::angles:
//   accelerometer, static row:  x = A · [0, 0, g]
//   gyroscope,     static row:  x = A · Ω_enu(φ)                          (Earth rate)
//   gyroscope,     rate row:    x = rate_step_reference_body_radps(A, ω_table, φ)
//   accelerometer, rate row:    not used (the table's spin adds centripetal terms).
// With commanded angles the table rate of a rate row is carried over to the commanded
// attitude as ω_cmd = A_cmd · A_encᵀ · ω_body: the spin axis is fixed in ENU over the step,
// so the error of the commanded attitude turns the spin axis as seen by the body.
//
// How the scalar (norm-based) fits use a row. The norm |P⁻¹(y − B)| of a noisy mean is
// biased upwards (Rician: E|z| ≈ |x| + σ²/|x| per row, which does not average out), so a row
// whose stated noise of the mean is above kResolvedFraction · |x| — a MEMS gyroscope's static
// row at Earth rate — enters through its squared norm, corrected by its expectation:
//   q = |P⁻¹(y − B)|² − |x|² − tr(P⁻¹ C P⁻ᵀ),   E[q] = 0 exactly at the truth
// for y ~ N(P U x + B, C) whatever the noise (NormResidual::squared; nonlinear_scalar.hpp and
// linear_scalar.hpp say how each fit weights it). Rows below the threshold keep the plain
// norm residual (its bias there is under 5 % of their sigma). The correction needs C, so
// squared rows are formed only when every row of the triad states its noise; otherwise the
// previous rule holds: a gyroscope static row that does not resolve Earth rate, or states no
// noise, is left out when the file has rate rows, and kept as a plain norm row when it has
// none (navigation grade: Earth rate is all there is). The vector method is linear in y and
// uses every row as it is.
//
// Noise: cov_y = diag(std²) / samples when std and samples (> 0) are given for the row.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibrate.hpp"

namespace calstand::calibration {

inline constexpr double kResolvedFraction = 0.05;

// The residual a scalar fit takes from a row (see above).
enum class NormResidual { norm, squared };

struct Observation {
  int position_index = 0;
  StepKind kind = StepKind::static_step;
  Eigen::Vector3d y = Eigen::Vector3d::Zero();  // measured mean, triad units
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // reference in body axes, same units
  std::optional<Eigen::Matrix3d> cov_y;         // covariance of the mean
  NormResidual residual = NormResidual::norm;   // scalar fits only
};

struct TriadRows {
  std::vector<Observation> rows;
  std::string reason;  // why there are no rows, when rows is empty
};

// for_scalar_fit selects the rules above (true for linear/nonlinear).
// Throws std::invalid_argument when commanded angles are asked for and a row lacks them.
TriadRows build_observations(const Positions& positions, const SolveOptions& options, Triad triad,
                             bool for_scalar_fit);

// The scalar fits' choice of rows and residuals (the rules above) for one triad's rows as
// build_observations forms them; build_observations(…, true) applies it. Public so that
// plan-check (planning/plan_observability.hpp) predicts from the rule itself, not a copy.
std::vector<Observation> scalar_fit_rows(std::vector<Observation> rows, Triad triad);

// All rows carry cov_y (then the fit weights by it and trusts it for the covariance).
bool noise_stated(const std::vector<Observation>& rows);

}  // namespace calstand::calibration
