#pragma once
// From positions to the rows one triad is fitted to: a measured mean y and the reference x
// it should equal (in body axes), with the covariance of the mean when the file states it.
//
// Reference vectors (SPEC §2, §3), A the attitude chosen by SolveOptions::angles:
//   accelerometer, static row:  x = A · [0, 0, g]
//   gyroscope,     static row:  x = A · Ω_enu(φ)                          (Earth rate)
//   gyroscope,     rate row:    x = rate_step_reference_body_radps(A, ω_table, φ)
//   accelerometer, rate row:    not used (the table's spin adds centripetal terms).
// With commanded angles the table rate of a rate row is carried over to the commanded
// attitude as ω_cmd = A_cmd · A_encᵀ · ω_body: the spin axis is fixed in ENU over the step,
// so the error of the commanded attitude turns the spin axis as seen by the body.
//
// Which gyroscope static rows are used by the scalar (norm-based) fits: |y − B| at Earth
// rate means something only when the mean resolves Ω. A static row is kept when the file
// has no rate rows (navigation grade: Earth rate is all there is), or when its stated noise
// of the mean is below kResolvedFraction · |x|; otherwise (MEMS) the norm of a
// noise-dominated vector is biased (Rician) and the row is left out. The vector method is
// linear in y and uses every row.
//
// Noise: cov_y = diag(std²) / samples when std and samples (> 0) are given for the row.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibrate.hpp"

namespace calstand::calibration {

inline constexpr double kResolvedFraction = 0.05;

struct Observation {
  int position_index = 0;
  StepKind kind = StepKind::static_step;
  Eigen::Vector3d y = Eigen::Vector3d::Zero();  // measured mean, triad units
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // reference in body axes, same units
  std::optional<Eigen::Matrix3d> cov_y;         // covariance of the mean
};

struct TriadRows {
  std::vector<Observation> rows;
  std::string reason;  // why there are no rows, when rows is empty
};

// For_scalar_fit selects the gyroscope static-row rule above (true for linear/nonlinear).
// Throws std::invalid_argument when commanded angles are asked for and a row lacks them.
TriadRows build_observations(const Positions& positions, const SolveOptions& options, Triad triad,
                             bool for_scalar_fit);

// All rows carry cov_y (then the fit weights by it and trusts it for the covariance).
bool noise_stated(const std::vector<Observation>& rows);

}  // namespace calstand::calibration
