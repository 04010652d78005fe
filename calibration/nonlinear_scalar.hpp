#pragma once
// The exact scalar estimator (SPEC §2): |P⁻¹(y_i − B)| = |x_i| for the symmetric P(θ) of
// scale_model.hpp and the bias B. Only |x_i| enters (g, or the known rate), not the
// attitude, so stand-angle errors cannot reach the estimate; the attitude serves the
// linear starting point and the observability check (through the Jacobian's rank).
//
// Residual r_i = |z_i| − |x_i|, z_i = P⁻¹(y_i − B), with the Jacobian (u = z/|z|)
//   ∂r/∂B      = −uᵀ P⁻¹
//   ∂r/∂P_jk   = −(P⁻ᵀu)_j z_k   (P_jk and P_kj together for a pair: p_jk = 2 P_jk)
// Row weight 1/σ_i with σ_i² = uᵀ P⁻¹ Σ_y P⁻ᵀ u for a stated covariance of the mean, else
// 1 (equal absolute errors in the triad's units). Gauss–Newton with truncated-SVD steps
// (the rank of the linear fit's Jacobian; unobservable directions are not moved) and step
// halving when a step does not reduce the weighted cost; started from solve_linear.

#include <vector>

#include "calibration/observations.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

TriadEstimate solve_nonlinear(const std::vector<Observation>& rows);

// The same from a given start (physical θ); for tests and for callers with a better start.
TriadEstimate solve_nonlinear_from(const std::vector<Observation>& rows, const Vector9d& theta_start);

}  // namespace calstand::calibration
