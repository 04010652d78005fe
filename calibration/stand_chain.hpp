#pragma once
// Stand kinematics (docs/configuration.md): stand angles → body attitude, and the spin axis of a
// rate step.
//
// A stand is a chain of 1–3 rotary axes, outermost first. Frames:
//   ENU --A_base--> stand base --A_1(θ_1)--> axis 1 carriage --…--> axis n carriage
//       --A_mount--> IMU body.
// Every A maps the components of a vector in the parent frame to the child frame
// (v_child = A · v_parent), like the paper's A (ENU → body). Hence
//   A = A_mount · A_n(θ_n) · … · A_1(θ_1) · A_base,    A_i(θ) = R(axis_i, θ)ᵀ,
// with R the active right-hand rotation (calibration::rotation_about) and axis_i the unit vector
// of axis i in its parent's frame (for axis 1: the base frame). A_base and A_mount come from
// Euler–Krylov angles in degrees through the paper's half-angle formulas.
//
// A positive θ_i turns the carriage right-handed about axis_i; a gyroscope on it then reads
// +θ̇_i along spin_axis_body(…, i). Angles are in degrees (they come from encoders and plans).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calibration/attitude.hpp"

namespace calstand::calibration {

struct StandAxisGeometry {
  std::string name;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // in the parent's frame; normalised here
};

class StandChain {
 public:
  // base/mount: Euler–Krylov (α, β, γ) in degrees. Throws std::invalid_argument for an empty
  // chain, more than 3 axes, a zero axis vector or duplicate names (config/ checks these
  // earlier with located messages; this is the last line of defence).
  StandChain(std::vector<StandAxisGeometry> axes, const Eigen::Vector3d& base_ek_deg,
             const Eigen::Vector3d& mount_ek_deg);

  int axis_count() const { return static_cast<int>(axes_.size()); }
  const std::string& axis_name(int i) const { return axes_.at(i).name; }
  std::vector<std::string> axis_names() const;
  // Index of the axis with that name, or -1.
  int axis_index(const std::string& name) const;
  const Eigen::Vector3d& axis_vector(int i) const { return axes_.at(i).axis; }

  // The same stand with the IMU remounted (a prompt step of a plan).
  StandChain with_mount(const Eigen::Vector3d& mount_ek_deg) const;

  const Eigen::Matrix3d& base_dcm() const { return A_base_; }
  const Eigen::Matrix3d& mount_dcm() const { return A_mount_; }

  // A (ENU → body) for the stand angles, outermost first (size must equal axis_count()).
  Eigen::Matrix3d dcm(const std::vector<double>& angles_deg) const;
  // The same as the paper's quaternion (a ≥ 0).
  Quaternion attitude(const std::vector<double>& angles_deg) const;
  // Unit angular-rate vector, in body axes, of a positive turn of axis axis_index at those
  // angles: A_mount · A_n · … · A_{i+1} · axis_i. Independent of θ_i itself.
  Eigen::Vector3d spin_axis_body(const std::vector<double>& angles_deg, int axis_index) const;

 private:
  void check_size(const std::vector<double>& angles_deg) const;
  std::vector<StandAxisGeometry> axes_;
  Eigen::Matrix3d A_base_;
  Eigen::Matrix3d A_mount_;
};

// A_i(θ) = R(axis, θ)ᵀ: parent → child components of a carriage turned by θ about axis.
Eigen::Matrix3d axis_dcm(const Eigen::Vector3d& axis, double angle_deg);

// The paper's A from Euler–Krylov angles in degrees.
Eigen::Matrix3d dcm_from_euler_krylov_deg(const Eigen::Vector3d& ek_deg);

}  // namespace calstand::calibration
