#pragma once
// The simulated IMU's truth model (docs/calibration.md): per triad
//     y = (I + M) · x + B + b_gm(t) + b_rw(t) + w,   then quantized to the LSB q:
//     y ← q · round(y / q)
// x is the true input in body axes: specific force f = A · [0, 0, +g] for the accelerometers
// (the IMU sits at the table's centre: no lever-arm or centripetal terms), angular rate
// ω = A · Ω_enu + ω_table for the gyroscopes, A the true attitude (ENU → body).
//   w     white noise, σ = white · √rate_hz per sample (white is a density, unit/√Hz);
//   b_gm  first-order Gauss–Markov, b ← φ b + σ_bi √(1 − φ²) n, φ = e^(−dt/τ), started in its
//         stationary distribution (so the bias of a run is B + one N(0, σ_bi²) draw);
//   b_rw  random walk, b ← b + random_walk · √dt · n, started at 0.
// Each of the six processes (white, GM, RW × two triads) is its own random stream and draws
// exactly three normals per sample, so sample k is a pure function of (seed, k, x history).

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "sim_stand/random_streams.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

class TriadModel {
 public:
  TriadModel(const TriadTruth& truth, double rate_hz, uint64_t seed, StreamId white,
             StreamId bias_instability, StreamId random_walk);

  // One sample for the true input x (advances the noise processes by one sample).
  Eigen::Vector3d sample(const Eigen::Vector3d& x);
  // The noise-free part (I + M)·x + B: what the mean of many samples converges to.
  Eigen::Vector3d deterministic(const Eigen::Vector3d& x) const;
  const TriadTruth& truth() const { return truth_; }

 private:
  TriadTruth truth_;
  double white_sigma_;
  double phi_;
  double gm_drive_sigma_;
  double rw_step_sigma_;
  std::mt19937_64 white_rng_, gm_rng_, rw_rng_;
  Eigen::Vector3d gm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rw_ = Eigen::Vector3d::Zero();
};

struct ImuSample {
  uint64_t index = 0;
  Eigen::Vector3d acc_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  double temperature_c = 25.0;
};

class ImuModel {
 public:
  // gravity_mps2: the site's g; earth_rate_enu_radps: [0, Ω cos φ, Ω sin φ].
  ImuModel(const SimConfig& sim, double gravity_mps2, const Eigen::Vector3d& earth_rate_enu_radps);

  // The next sample for the true attitude A (ENU → body) and the table's angular rate in body
  // axes (rad/s, Earth rate excluded).
  ImuSample next(const Eigen::Matrix3d& A, const Eigen::Vector3d& table_rate_body_radps);

  Eigen::Vector3d true_specific_force(const Eigen::Matrix3d& A) const;
  Eigen::Vector3d true_rate(const Eigen::Matrix3d& A, const Eigen::Vector3d& table_rate) const;
  const TriadModel& accelerometer() const { return acc_; }
  const TriadModel& gyroscope() const { return gyro_; }
  uint64_t samples() const { return index_; }

 private:
  TriadModel acc_, gyro_;
  double g_;
  Eigen::Vector3d omega_enu_;
  double temperature_c_;
  uint64_t index_ = 0;
};

}  // namespace calstand::sim
