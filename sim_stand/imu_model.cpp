#include "sim_stand/imu_model.hpp"

#include <cmath>

namespace calstand::sim {
namespace {

Eigen::Vector3d normals(std::mt19937_64& rng) {
  const double a = standard_normal(rng);
  const double b = standard_normal(rng);
  const double c = standard_normal(rng);
  return {a, b, c};
}

}  // namespace

TriadModel::TriadModel(const TriadTruth& truth, double rate_hz, uint64_t seed, StreamId white,
                       StreamId bias_instability, StreamId random_walk)
    : truth_(truth),
      white_rng_(make_stream(seed, white)),
      gm_rng_(make_stream(seed, bias_instability)),
      rw_rng_(make_stream(seed, random_walk)) {
  const double dt = 1.0 / rate_hz;
  white_sigma_ = truth.white * std::sqrt(rate_hz);
  phi_ = std::exp(-dt / truth.bias_instability_tau_s);
  gm_drive_sigma_ = truth.bias_instability * std::sqrt(1.0 - phi_ * phi_);
  rw_step_sigma_ = truth.random_walk * std::sqrt(dt);
  gm_ = truth.bias_instability * normals(gm_rng_);  // stationary start
}

Eigen::Vector3d TriadModel::deterministic(const Eigen::Vector3d& x) const {
  return truth_.measure(x);
}

Eigen::Vector3d TriadModel::sample(const Eigen::Vector3d& x) {
  gm_ = phi_ * gm_ + gm_drive_sigma_ * normals(gm_rng_);
  rw_ += rw_step_sigma_ * normals(rw_rng_);
  Eigen::Vector3d y = deterministic(x) + gm_ + rw_ + white_sigma_ * normals(white_rng_);
  if (truth_.quantization > 0) {
    for (int i = 0; i < 3; ++i) y[i] = truth_.quantization * std::round(y[i] / truth_.quantization);
  }
  return y;
}

ImuModel::ImuModel(const SimConfig& sim, double gravity_mps2,
                   const Eigen::Vector3d& earth_rate_enu_radps)
    : acc_(sim.accelerometer, sim.imu_rate_hz, sim.seed, StreamId::acc_white,
           StreamId::acc_bias_instability, StreamId::acc_random_walk),
      gyro_(sim.gyroscope, sim.imu_rate_hz, sim.seed, StreamId::gyro_white,
            StreamId::gyro_bias_instability, StreamId::gyro_random_walk),
      g_(gravity_mps2),
      omega_enu_(earth_rate_enu_radps),
      temperature_c_(sim.temperature_c) {}

Eigen::Vector3d ImuModel::true_specific_force(const Eigen::Matrix3d& A) const {
  return A * Eigen::Vector3d(0, 0, g_);
}

Eigen::Vector3d ImuModel::true_rate(const Eigen::Matrix3d& A,
                                    const Eigen::Vector3d& table_rate) const {
  return A * omega_enu_ + table_rate;
}

ImuSample ImuModel::next(const Eigen::Matrix3d& A, const Eigen::Vector3d& table_rate_body_radps) {
  ImuSample s;
  s.index = index_++;
  s.acc_mps2 = acc_.sample(true_specific_force(A));
  s.gyro_radps = gyro_.sample(true_rate(A, table_rate_body_radps));
  s.temperature_c = temperature_c_;
  return s;
}

}  // namespace calstand::sim
