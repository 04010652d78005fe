#include "planning/imu_truth.hpp"

namespace calstand::plans {

ImuTruth paper_truth(double g_mps2, double gyro_reference_radps) {
  Eigen::Matrix3d M;
  // rows: x, y, z sensor; M = [[e_x, δ_xy, δ_xz], [δ_yx, e_y, δ_yz], [δ_zx, δ_zy, e_z]]
  M << 2e-4, 2e-4, 2e-4,  //
      2e-4, 4e-4, -2e-4,  //
      2e-4, -2e-4, 4e-4;
  ImuTruth t;
  t.accelerometer = {M, Eigen::Vector3d::Constant(2e-4 * g_mps2)};
  t.gyroscope = {M, Eigen::Vector3d::Constant(2e-4 * gyro_reference_radps)};
  return t;
}

calibration::Positions synthetic_positions(const std::vector<NominalStep>& steps,
                                           const calibration::StandChain& chain,
                                           const std::vector<double>& offsets_deg,
                                           const ImuTruth& truth, const calibration::Site& site) {
  const double g = calibration::site_gravity_mps2(site);
  const Eigen::Vector3d omega_enu = calibration::earth_rate_enu_radps(site.latitude_deg);
  calibration::Positions out;
  for (const NominalStep& n : steps) {
    const calibration::StandChain c =
        n.remount_ek_deg ? chain.with_mount(*n.remount_ek_deg) : chain;
    std::vector<double> true_deg = n.angles_deg;
    for (size_t k = 0; k < true_deg.size() && k < offsets_deg.size(); ++k)
      true_deg[k] += offsets_deg[k];
    const Eigen::Matrix3d A_true = c.dcm(true_deg);

    calibration::Position p;
    p.index = n.step_index;
    p.kind = n.kind == StepKind::rate_step ? calibration::StepKind::rate_step
                                           : calibration::StepKind::static_step;
    for (int k = 0; k < c.axis_count(); ++k) {
      p.cmd_deg[c.axis_name(k)] = n.angles_deg[k];
      p.enc_deg[c.axis_name(k)] = true_deg[k];
    }
    p.q_encoder = calibration::quaternion_from_dcm(A_true);
    p.q_commanded = calibration::quaternion_from_dcm(c.dcm(n.angles_deg));
    Eigen::Vector3d omega = A_true * omega_enu;
    if (n.kind == StepKind::rate_step) {
      p.rate_body_radps =
          c.spin_axis_body(true_deg, n.rate_axis) * (n.rate_dps * calibration::kDegToRad);
      omega =
          calibration::rate_step_reference_body_radps(A_true, p.rate_body_radps, site.latitude_deg);
    }
    const Eigen::Vector3d f = A_true * Eigen::Vector3d(0, 0, g);
    p.acc_mean_mps2 = truth.accelerometer.measure(f);
    p.gyro_mean_radps = truth.gyroscope.measure(omega);
    out.push_back(p);
  }
  return out;
}

}  // namespace calstand::plans
