#pragma once
// The scalar method's 9 numbers as matrices, and back (docs/calibration.md).
//
// θ = [B (3) | e (3) | p_xy, p_xz, p_yz] in triad_estimate.hpp's order. The symmetric factor
//   P(θ) = I + diag(e) + ½ [[0, p_xy, p_xz], [p_xy, 0, p_yz], [p_xz, p_yz, 0]]
// so that e_j = P_jj − 1 and p_jk = 2 P_jk exactly, and |P⁻¹(y − B)| = |x| for
// y = (I + M)x + B with P = ((I + M)(I + M)ᵀ)^½ (the left polar factor of I + M).

#include <Eigen/Core>

#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

Eigen::Matrix3d symmetric_factor(const Vector9d& theta);

// θ from P (symmetric) and B.
Vector9d theta_from_symmetric(const Eigen::Matrix3d& P, const Eigen::Vector3d& B);

// ((F Fᵀ)^½), the symmetric positive factor of F = P · U (F invertible).
Eigen::Matrix3d left_polar_symmetric(const Eigen::Matrix3d& F);

// The 9 scalar-method numbers of y = (I + M)x + B: θ_from_symmetric(left_polar(I + M), B).
Vector9d scalar_parameters_of(const Eigen::Matrix3d& M, const Eigen::Vector3d& B);

}  // namespace calstand::calibration
