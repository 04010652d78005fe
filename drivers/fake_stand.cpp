#include "drivers/fake_stand.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "calibration/attitude.hpp"
#include "calibration/reference.hpp"

namespace calstand::drivers {

using calibration::kDegToRad;

int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

namespace {
Eigen::Matrix3d euler_krylov_dcm(const config::EulerKrylovDeg& e) {
  return calibration::dcm_from_quaternion(calibration::quaternion_from_euler_krylov(
      e.alpha_deg * kDegToRad, e.beta_deg * kDegToRad, e.gamma_deg * kDegToRad));
}
}  // namespace

FakeStand::FakeStand(const config::StandConfig& config, FakeStandTruth truth)
    : config_(config),
      truth_(std::move(truth)),
      g_mps2_(calibration::site_gravity_mps2(config.site)),
      rng_(truth_.seed) {
  axes_.resize(config_.table.axes.size());
  for (size_t i = 0; i < axes_.size(); ++i)
    axes_[i].max_rate_dps = std::max(1.0, config_.table.axes[i].max_rate_dps);
  truth_.angle_bias_deg.resize(axes_.size(), 0.0);
}

void FakeStand::advance(int64_t now_ns) {
  if (t_ns_ < 0) t_ns_ = now_ns;
  const double dt_s = std::max<int64_t>(0, now_ns - t_ns_) * 1e-9;
  t_ns_ = std::max(t_ns_, now_ns);
  for (Axis& a : axes_) {
    switch (a.mode) {
      case Mode::hold:
        break;
      case Mode::moving: {
        const double step = a.max_rate_dps * dt_s;
        const double diff = a.target_deg - a.angle_deg;
        if (std::abs(diff) <= step) {
          a.angle_deg = a.target_deg;
          a.mode = Mode::hold;
        } else {
          a.angle_deg += std::copysign(step, diff);
        }
        break;
      }
      case Mode::spinning:
        a.angle_deg = std::remainder(a.angle_deg + a.rate_dps * dt_s, 360.0);
        break;
    }
  }
}

void FakeStand::command_move(int axis, double target_deg, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  a.mode = Mode::moving;
  a.rate_dps = 0.0;
  a.target_deg = target_deg + truth_.angle_bias_deg[axis];
}

void FakeStand::command_rate(int axis, double rate_dps, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  a.mode = Mode::spinning;
  a.rate_dps = rate_dps;
  a.spin_since_ns = now_ns;
}

void FakeStand::command_stop(int axis, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  a.mode = Mode::hold;
  a.rate_dps = 0.0;
}

std::vector<FakeAxisReading> FakeStand::read(int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  std::vector<FakeAxisReading> out;
  for (const Axis& a : axes_) {
    FakeAxisReading r;
    r.angle_deg = a.angle_deg;
    r.rate_dps = a.mode == Mode::spinning ? a.rate_dps : 0.0;
    r.in_position = a.mode == Mode::hold ||
                    (a.mode == Mode::spinning && now_ns - a.spin_since_ns >= truth_.spinup_s * 1e9);
    out.push_back(r);
  }
  return out;
}

Eigen::Matrix3d FakeStand::attitude(const std::vector<double>& angles_deg) const {
  Eigen::Matrix3d A = euler_krylov_dcm(config_.stand.base);
  for (size_t i = 0; i < angles_deg.size(); ++i)
    A = calibration::rotation_about(config_.table.axes[i].axis, angles_deg[i] * kDegToRad)
            .transpose() *
        A;
  return euler_krylov_dcm(config_.stand.mount) * A;
}

Eigen::Vector3d FakeStand::table_rate_body_radps(const std::vector<double>& angles_deg,
                                                 const std::vector<double>& rates_dps) const {
  // Axis i turns frame i relative to frame i−1; its rate vector is axis_i in frame i (which
  // A_i leaves unchanged), carried to the body by the axes inside it and the mount.
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < angles_deg.size(); ++i) {
    Eigen::Matrix3d inner = Eigen::Matrix3d::Identity();
    for (size_t j = i + 1; j < angles_deg.size(); ++j)
      inner = calibration::rotation_about(config_.table.axes[j].axis, angles_deg[j] * kDegToRad)
                  .transpose() *
              inner;
    omega += inner * config_.table.axes[i].axis.normalized() * (rates_dps[i] * kDegToRad);
  }
  return euler_krylov_dcm(config_.stand.mount) * omega;
}

void FakeStand::imu_sample(int64_t now_ns, Eigen::Vector3d& acc_mps2,
                           Eigen::Vector3d& gyro_radps) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  std::vector<double> angles, rates;
  for (const Axis& a : axes_) {
    angles.push_back(a.angle_deg);
    rates.push_back(a.mode == Mode::spinning ? a.rate_dps : 0.0);
  }
  const Eigen::Matrix3d A = attitude(angles);
  const Eigen::Vector3d f = A * Eigen::Vector3d(0, 0, g_mps2_);
  const Eigen::Vector3d w = A * calibration::earth_rate_enu_radps(config_.site.latitude_deg) +
                            table_rate_body_radps(angles, rates);
  Eigen::Vector3d n_acc, n_gyro;
  for (int k = 0; k < 3; ++k) n_acc[k] = normal_(rng_) * truth_.acc.noise_sd;
  for (int k = 0; k < 3; ++k) n_gyro[k] = normal_(rng_) * truth_.gyro.noise_sd;
  acc_mps2 = (Eigen::Matrix3d::Identity() + truth_.acc.M) * f + truth_.acc.B + n_acc;
  gyro_radps = (Eigen::Matrix3d::Identity() + truth_.gyro.M) * w + truth_.gyro.B + n_gyro;
}

}  // namespace calstand::drivers
