#include "calibration/stand_chain.hpp"

#include <set>
#include <stdexcept>

namespace calstand::calibration {

Eigen::Matrix3d axis_dcm(const Eigen::Vector3d& axis, double angle_deg) {
  return rotation_about(axis, angle_deg * kDegToRad).transpose();
}

Eigen::Matrix3d dcm_from_euler_krylov_deg(const Eigen::Vector3d& ek_deg) {
  return dcm_from_quaternion(quaternion_from_euler_krylov(
      ek_deg.x() * kDegToRad, ek_deg.y() * kDegToRad, ek_deg.z() * kDegToRad));
}

StandChain::StandChain(std::vector<StandAxisGeometry> axes, const Eigen::Vector3d& base_ek_deg,
                       const Eigen::Vector3d& mount_ek_deg)
    : axes_(std::move(axes)),
      A_base_(dcm_from_euler_krylov_deg(base_ek_deg)),
      A_mount_(dcm_from_euler_krylov_deg(mount_ek_deg)) {
  if (axes_.empty() || axes_.size() > 3)
    throw std::invalid_argument("a stand has 1 to 3 axes, not " + std::to_string(axes_.size()));
  std::set<std::string> names;
  for (auto& a : axes_) {
    const double n = a.axis.norm();
    if (!(n > 1e-12)) throw std::invalid_argument("axis '" + a.name + "' has a zero vector");
    a.axis /= n;
    if (!names.insert(a.name).second)
      throw std::invalid_argument("axis name '" + a.name + "' appears twice");
  }
}

StandChain StandChain::with_mount(const Eigen::Vector3d& mount_ek_deg) const {
  StandChain out = *this;
  out.A_mount_ = dcm_from_euler_krylov_deg(mount_ek_deg);
  return out;
}

std::vector<std::string> StandChain::axis_names() const {
  std::vector<std::string> out;
  for (const auto& a : axes_) out.push_back(a.name);
  return out;
}

int StandChain::axis_index(const std::string& name) const {
  for (int i = 0; i < axis_count(); ++i)
    if (axes_[i].name == name) return i;
  return -1;
}

void StandChain::check_size(const std::vector<double>& angles_deg) const {
  if (angles_deg.size() != axes_.size())
    throw std::invalid_argument("stand has " + std::to_string(axes_.size()) + " axes, got " +
                                std::to_string(angles_deg.size()) + " angles");
}

Eigen::Matrix3d StandChain::dcm(const std::vector<double>& angles_deg) const {
  check_size(angles_deg);
  Eigen::Matrix3d A = A_base_;
  for (int i = 0; i < axis_count(); ++i) A = axis_dcm(axes_[i].axis, angles_deg[i]) * A;
  return A_mount_ * A;
}

Quaternion StandChain::attitude(const std::vector<double>& angles_deg) const {
  return quaternion_from_dcm(dcm(angles_deg));
}

Eigen::Vector3d StandChain::spin_axis_body(const std::vector<double>& angles_deg,
                                           int axis_index) const {
  check_size(angles_deg);
  if (axis_index < 0 || axis_index >= axis_count())
    throw std::invalid_argument("no stand axis #" + std::to_string(axis_index));
  // The carriage of axis i turns about axis_i, whose components are the same in the parent
  // and the child frame; the carriages inside it and the mount carry it to the body.
  Eigen::Vector3d v = axes_[axis_index].axis;
  for (int k = axis_index + 1; k < axis_count(); ++k)
    v = axis_dcm(axes_[k].axis, angles_deg[k]) * v;
  return (A_mount_ * v).normalized();
}

}  // namespace calstand::calibration
