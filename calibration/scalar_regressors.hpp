#pragma once
// The paper's scalar regressors (eq. 1–3): one row of G (accelerometers) or Ω (gyroscopes).
//
// With y = (I + M)·x + B, u = y/|x|, x̄ = x/|x| and b = B/|x|, to first order in M and b
//   ½(|u|² − 1) = b·x̄ + Σ_j e_j x̄_j² + p_xy x̄_x x̄_y + p_xz x̄_x x̄_z + p_yz x̄_y x̄_z
// where e_j = M_jj and p_jk = δ_jk + δ_kj (docs/calibration.md's sign convention, f = A·[0, 0,
// +g]). The paper writes the pair coefficients with its own δ signs and column order; the row here
// follows the parameter order of triad_estimate.hpp:
//   [x, y, z, x², y², z², xy, xz, yz]  for the unit vector x̄ = (x, y, z).

#include <Eigen/Core>

namespace calstand::calibration {

Eigen::Matrix<double, 1, 9> scalar_regressor_row(const Eigen::Vector3d& x_unit);

// First-order left-hand side of the paper's eq. 1–2: ½(|y|²/|x|² − 1), for |x| > 0.
double scalar_observation(const Eigen::Vector3d& y, double reference_norm);

}  // namespace calstand::calibration
