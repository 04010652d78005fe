#pragma once
// The error model of one sensor triad, y = (I + M)·x + B: x the true input in body axes, y what
// the triad reports. M holds the scale errors e_j = M_jj on its diagonal and the
// non-orthogonality terms δ_jk = M_jk off it; B is the bias. The scalar methods see only the
// symmetric pairs p_jk = M_jk + M_kj, so the scalar parameters are θ = (B, diag M, p_xy, p_xz,
// p_yz) in triad_estimate.hpp's order, and a model built from them splits each pair evenly
// (δ_jk = δ_kj = p_jk / 2). The one copy of this model for planning, sim_stand and the fakes;
// tests keep their own. Pure.

#include <Eigen/Core>

#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

struct TriadModel {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // full; scale errors on the diagonal
  Eigen::Vector3d B = Eigen::Vector3d::Zero();  // bias, the triad's unit (m/s² or rad/s)

  // y = (I + M)·x + B.
  Eigen::Vector3d measure(const Eigen::Vector3d& x) const;
  // x = (I + M)⁻¹·(y − B), the inverse of measure (I + M must be invertible).
  Eigen::Vector3d compensate(const Eigen::Vector3d& y) const;

  // The pairs p_xy, p_xz, p_yz = M_jk + M_kj.
  Eigen::Vector3d nonorthogonality() const;
  // θ = (bias x y z, scale_error x y z, nonorthogonality xy xz yz).
  Vector9d scalar_parameters() const;
  // The symmetric model of θ: M_jj = e_j, M_jk = M_kj = p_jk / 2.
  static TriadModel from_scalar_parameters(const Vector9d& theta);
  // Sets the off-diagonal of M from the pairs, split evenly; the diagonal stays.
  void set_nonorthogonality(const Eigen::Vector3d& pairs);
};

}  // namespace calstand::calibration
