#include "test_support/fake_stand.hpp"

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
  truth_.angle_bias_deg.resize(axes_.size(), 0.0);
  truth_.start_deg.resize(axes_.size(), 0.0);
  for (size_t i = 0; i < axes_.size(); ++i) {
    axes_[i].max_rate_dps = std::max(1.0, config_.table.axes[i].max_rate_dps);
    axes_[i].accel_dps2 = config_.table.axes[i].max_accel_dps2;
    axes_[i].angle_deg = axes_[i].min_seen_deg = axes_[i].max_seen_deg = truth_.start_deg[i];
  }
}

void FakeStand::fault_axis(Axis& a, bool watchdog) {
  a.fault = true;
  a.watchdog = a.watchdog || watchdog;
  if (a.mode != Mode::hold) a.mode = Mode::braking;
  if (a.mode == Mode::braking && a.rate_dps == 0.0) a.mode = Mode::hold;
}

void FakeStand::step_axis(size_t i, double dt_s) {
  Axis& a = axes_[i];
  const config::TableAxis& cfg = config_.table.axes[i];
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
    case Mode::braking: {
      // A drive that faulted brakes with its quick-stop ramp.
      const double accel = (a.fault ? 4.0 : 1.0) * a.accel_dps2;
      const double goal = a.mode == Mode::spinning ? a.rate_cmd_dps * truth_.rate_scale : 0.0;
      const double dv = std::clamp(goal - a.rate_dps, -accel * dt_s, accel * dt_s);
      const double v0 = a.rate_dps;
      a.rate_dps += dv;
      a.angle_deg += 0.5 * (v0 + a.rate_dps) * dt_s;
      if (a.mode == Mode::braking && a.rate_dps == 0.0) a.mode = Mode::hold;
      break;
    }
  }
  a.min_seen_deg = std::min(a.min_seen_deg, a.angle_deg);
  a.max_seen_deg = std::max(a.max_seen_deg, a.angle_deg);
  // The drive's own limit switches sit on the soft limits here: past one it faults.
  if (!cfg.continuous && !a.fault &&
      (a.angle_deg < cfg.min_deg - 1e-6 || a.angle_deg > cfg.max_deg + 1e-6))
    fault_axis(a, false);
}

void FakeStand::advance(int64_t now_ns) {
  if (t_ns_ < 0) t_ns_ = now_ns;
  const int64_t dt_ns = std::max<int64_t>(0, now_ns - t_ns_);
  t_ns_ = std::max(t_ns_, now_ns);
  // Integrate in steps of at most 1 ms so that ramps and limit crossings stay exact enough.
  const int steps = static_cast<int>(std::min<int64_t>(100000, dt_ns / 1'000'000 + 1));
  const double dt_s = dt_ns * 1e-9 / steps;
  for (int k = 0; k < steps && dt_ns > 0; ++k)
    for (size_t i = 0; i < axes_.size(); ++i) step_axis(i, dt_s);
  const auto& hb = config_.table.heartbeat;
  if (hb && last_heartbeat_ns_ != 0 &&
      now_ns - last_heartbeat_ns_ > int64_t{hb->watchdog_ms} * 1'000'000) {
    for (Axis& a : axes_)
      if (!a.fault || !a.watchdog) fault_axis(a, true);
  }
}

void FakeStand::command_move(int axis, double target_deg, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  const config::TableAxis& cfg = config_.table.axes.at(axis);
  if (a.fault) return;  // a faulted drive ignores motion commands
  if (!cfg.continuous && (target_deg < cfg.min_deg - 1e-9 || target_deg > cfg.max_deg + 1e-9)) {
    fault_axis(a, false);  // the drive refuses a target beyond its travel
    return;
  }
  a.mode = Mode::moving;
  a.rate_dps = 0.0;
  a.target_deg = target_deg + truth_.angle_bias_deg[axis];
}

void FakeStand::command_rate(int axis, double rate_dps, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  if (a.fault) return;
  a.mode = Mode::spinning;
  a.rate_cmd_dps = rate_dps;
}

void FakeStand::command_stop(int axis, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  a.mode = a.rate_dps != 0.0 ? Mode::braking : Mode::hold;
}

void FakeStand::command_reset(int axis, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  Axis& a = axes_.at(axis);
  a.fault = a.watchdog = false;
  last_heartbeat_ns_ = 0;  // the watchdog re-arms with the next heartbeat
}

void FakeStand::heartbeat(int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  last_heartbeat_ns_ = now_ns;
}

void FakeStand::raise_fault(int axis, int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  fault_axis(axes_.at(axis), false);
}

void FakeStand::power_cycle(int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  for (Axis& a : axes_) {
    a.mode = Mode::hold;
    a.rate_dps = 0.0;
    a.fault = a.watchdog = false;
  }
  last_heartbeat_ns_ = 0;
}

std::vector<FakeAxisReading> FakeStand::read(int64_t now_ns) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  std::vector<FakeAxisReading> out;
  for (const Axis& a : axes_) {
    FakeAxisReading r;
    r.angle_deg = a.angle_deg;
    r.rate_dps = a.rate_dps;
    r.in_position =
        !a.fault && (a.mode == Mode::hold ||
                     (a.mode == Mode::spinning &&
                      std::abs(a.rate_dps - a.rate_cmd_dps * truth_.rate_scale) < 1e-9));
    r.fault = a.fault;
    r.watchdog = a.watchdog;
    out.push_back(r);
  }
  return out;
}

std::vector<std::pair<double, double>> FakeStand::extremes_deg() {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<double, double>> out;
  for (const Axis& a : axes_) out.emplace_back(a.min_seen_deg, a.max_seen_deg);
  return out;
}

double FakeStand::resolve_modulo_target(int axis, double wrapped_deg, double modulo_deg) {
  std::lock_guard lock(mutex_);
  const config::TableAxis& cfg = config_.table.axes.at(axis);
  const double near = cfg.continuous ? axes_.at(axis).angle_deg : 0.5 * (cfg.min_deg + cfg.max_deg);
  return wrapped_deg + modulo_deg * std::round((near - wrapped_deg) / modulo_deg);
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

void FakeStand::imu_sample(int64_t now_ns, Eigen::Vector3d& acc_mps2, Eigen::Vector3d& gyro_radps) {
  std::lock_guard lock(mutex_);
  advance(now_ns);
  std::vector<double> angles, rates;
  for (const Axis& a : axes_) {
    angles.push_back(a.angle_deg);
    rates.push_back(a.mode == Mode::spinning || a.mode == Mode::braking ? a.rate_dps : 0.0);
  }
  const Eigen::Matrix3d A = attitude(angles);
  const Eigen::Vector3d f = A * Eigen::Vector3d(0, 0, g_mps2_);
  const Eigen::Vector3d w = A * calibration::earth_rate_enu_radps(config_.site.latitude_deg) +
                            table_rate_body_radps(angles, rates);
  Eigen::Vector3d n_acc, n_gyro;
  for (int k = 0; k < 3; ++k) n_acc[k] = normal_(rng_) * truth_.acc.noise_sd;
  for (int k = 0; k < 3; ++k) n_gyro[k] = normal_(rng_) * truth_.gyro.noise_sd;
  acc_mps2 = truth_.acc.measure(f) + n_acc;
  gyro_radps = truth_.gyro.measure(w) + n_gyro;
}

}  // namespace calstand::drivers
