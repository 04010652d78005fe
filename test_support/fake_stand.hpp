#pragma once
// FakeStand: the physics of an in-process rotary table with an IMU on it, shared by
// FakeTableDriver (called from the daemon's table thread) and FakeImuSource (on the
// io_context thread), so that tests drive the unmodified session engine without sockets.
//
// Truth model (docs/calibration.md): A = A_mount · A_n(θ_n) · … · A_1(θ_1) · A_base with A_i(θ) =
// R(axis_i, θ)ᵀ, computed here independently of calibration/stand_chain so that a test compares the
// daemon's kinematics against a second implementation. IMU: y = (I + M) x + B + white noise, with
// x = A · [0, 0, g] for the accelerometer and x = A · Ω_enu + ω_table_body for the gyroscope.
// Axes move at max_rate_dps; rate steps ramp to their rate and brake at the axis's
// max_accel_dps2; in_position reads 1 once an axis holds its target (or turns at its rate).
// Angles are continuous (the true angle; FakeTableDriver shows a modulo encoder wrapped).
//
// A real drive's behaviours, for the daemon's tests: limited travel (a target outside
// [min_deg, max_deg] is refused with a fault, and an axis that passes a limit faults and
// quick-stops at 4 · max_accel_dps2; the extremes it reached are kept), latched faults that
// only command.reset clears (stop does not), and the drive's communication watchdog: once the
// heartbeat has started, no heartbeat for watchdog_ms faults every axis (watchdog flag set).
// Time is CLOCK_MONOTONIC nanoseconds. Thread-safe: every public member locks one mutex.

#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <random>
#include <vector>

#include "calibration/triad_model.hpp"
#include "config/stand_config.hpp"

namespace calstand::drivers {

struct FakeTriadTruth : calibration::TriadModel {  // y = (I + M) x + B
  double noise_sd = 0.0;                           // white noise per sample, SI units
};

struct FakeStandTruth {
  FakeTriadTruth acc, gyro;
  std::vector<double>
      angle_bias_deg;             // true angle = commanded + bias (per axis), encoder reads true
  std::vector<double> start_deg;  // true angle at power-up (per axis, default 0)
  double rate_scale = 1.0;  // a drive that turns at rate_scale × the commanded rate (a fault)
  uint64_t seed = 1;
};

struct FakeAxisReading {
  double angle_deg = 0.0;
  double rate_dps = 0.0;
  bool in_position = true;
  bool fault = false;
  bool watchdog = false;  // the fault came from the communication watchdog
};

class FakeStand {
 public:
  FakeStand(const config::StandConfig& config, FakeStandTruth truth);

  // A move to an absolute angle (FakeTableDriver resolves a modulo target first).
  void command_move(int axis, double target_deg, int64_t now_ns);
  void command_rate(int axis, double rate_dps, int64_t now_ns);
  void command_stop(int axis, int64_t now_ns);
  void command_reset(int axis, int64_t now_ns);  // clears a latched fault
  void heartbeat(int64_t now_ns);
  void raise_fault(int axis, int64_t now_ns);
  // Power lost and back: the drives hold where they are, without a fault, watchdog unarmed.
  void power_cycle(int64_t now_ns);
  std::vector<FakeAxisReading> read(int64_t now_ns);
  // The lowest and highest true angle each axis reached since construction.
  std::vector<std::pair<double, double>> extremes_deg();
  // Where a modulo target lands: the equivalent within the travel (limited axis) or nearest
  // to where the axis is (continuous).
  double resolve_modulo_target(int axis, double wrapped_deg, double modulo_deg);

  // One IMU sample at now_ns (advances the physics and the noise generator).
  void imu_sample(int64_t now_ns, Eigen::Vector3d& acc_mps2, Eigen::Vector3d& gyro_radps);

  // The body attitude (ENU → body) and table rate in body axes for true angles/rates.
  Eigen::Matrix3d attitude(const std::vector<double>& angles_deg) const;
  Eigen::Vector3d table_rate_body_radps(const std::vector<double>& angles_deg,
                                        const std::vector<double>& rates_dps) const;

  const FakeStandTruth& truth() const { return truth_; }
  double gravity_mps2() const { return g_mps2_; }

 private:
  enum class Mode { hold, moving, spinning, braking };
  struct Axis {
    Mode mode = Mode::hold;
    double angle_deg = 0.0;  // true angle
    double target_deg = 0.0;
    double rate_dps = 0.0;  // actual rate while spinning or braking
    double rate_cmd_dps = 0.0;
    double max_rate_dps = 30.0;
    double accel_dps2 = 30.0;
    bool fault = false, watchdog = false;
    double min_seen_deg = 0.0, max_seen_deg = 0.0;
  };
  void advance(int64_t now_ns);  // caller holds mutex_
  void step_axis(size_t i, double dt_s);
  void fault_axis(Axis& a, bool watchdog);

  config::StandConfig config_;
  FakeStandTruth truth_;
  double g_mps2_;
  std::mutex mutex_;
  std::vector<Axis> axes_;
  int64_t t_ns_ = -1;
  int64_t last_heartbeat_ns_ = 0;  // 0: the watchdog is not armed yet
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

int64_t monotonic_now_ns();

}  // namespace calstand::drivers
