#pragma once
// Attitude in the paper's conventions (docs/calibration.md).
//
// Local frame ENU (x East, y North, z Up), the paper's oξηζ. The direction-cosine matrix A maps
// ENU components to body components, v_body = A · v_enu. A is written from the quaternion
// (a, b, c, d) exactly as in the paper:
//   A = [[a²+b²−c²−d², 2(bc+ad), 2(bd−ac)],
//        [2(bc−ad), a²−b²+c²−d², 2(cd+ab)],
//        [2(bd+ac), 2(cd−ab), a²−b²−c²+d²]]
// and the Euler–Krylov angles α, β, γ give (a, b, c, d) by the paper's half-angle formulas,
// which equal A = (R_y(γ) · R_x(β) · R_z(α))ᵀ. Files store the quaternion as qw,qx,qy,qz.

#include <Eigen/Core>

namespace calstand::calibration {

// The paper's quaternion (a, b, c, d) = (qw, qx, qy, qz); unit norm is the caller's promise
// except where a function says it normalises.
struct Quaternion {
  double a = 1.0, b = 0.0, c = 0.0, d = 0.0;
};

// A(a, b, c, d) of the paper: ENU → body.
Eigen::Matrix3d dcm_from_quaternion(const Quaternion& q);

// The inverse of dcm_from_quaternion for an orthonormal A (Shepperd's method, a ≥ 0).
Quaternion quaternion_from_dcm(const Eigen::Matrix3d& A);

// The paper's half-angle formulas.
Quaternion quaternion_from_euler_krylov(double alpha_rad, double beta_rad, double gamma_rad);

// Right-hand rotation by angle_rad about the unit vector axis (active: R · v turns v).
Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle_rad);

Quaternion normalized(const Quaternion& q);

constexpr double kDegToRad = 0.017453292519943295;
constexpr double kRadToDeg = 57.29577951308232;
constexpr double kArcsecToRad = kDegToRad / 3600.0;

}  // namespace calstand::calibration
