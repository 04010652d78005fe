#pragma once
// The [sim] section of standd.toml (docs/simulator.md): the simulator's truth model and its faults.
// standd's own parser ignores [sim]; sim_stand reads the same file twice, once through the
// shared config loader (the stand, table and IMU it must imitate) and once here.
//
// Units: angles in arcsec where they are small errors (stand-angle bias, encoder noise),
// degrees and deg/s for motion, SI for the IMU (m/s², rad/s). IMU noise terms follow IEEE
// Std 952 names: white = noise density (unit/√Hz), bias_instability = 1σ of a first-order
// Gauss–Markov process with correlation time bias_instability_tau_s, random_walk = rate random
// walk density (unit·/√s), quantization = LSB in the unit (0 = none).
// Every key is optional; the defaults make a perfect IMU on a perfect table.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/triad_model.hpp"

namespace calstand::sim {

// The deterministic part, y = (I + M)·x + B, plus the noise terms on top of it.
struct TriadTruth : calibration::TriadModel {
  double white = 0.0;             // noise density, unit/√Hz
  double bias_instability = 0.0;  // Gauss–Markov 1σ, unit
  double bias_instability_tau_s = 100.0;
  double random_walk = 0.0;   // unit/√s
  double quantization = 0.0;  // unit per LSB, 0 = none
};

struct AxisTruth {
  std::string name;
  double bias_arcsec = 0.0;           // true = commanded + bias + random (per move)
  double random_arcsec = 0.0;         // 1σ of the per-move error
  double encoder_noise_arcsec = 0.0;  // 1σ of each encoder read
};

struct TableTruth {
  double max_accel_dps2 = 90.0;
  double position_tolerance_deg = 0.001;  // in_position once the settle envelope is inside
  double rate_tolerance_dps = 0.01;       // rate mode: in_position once |v − v_cmd| ≤ this
  double settle_overshoot_deg = 0.01;     // amplitude of the damped ring after a move
  double settle_tau_s = 0.15;             // its decay time constant
  double settle_freq_hz = 3.0;            // its frequency
  int heartbeat_missed_periods = 3;       // counter unchanged this long → stop and fault
  std::vector<AxisTruth> axes;            // matched to [[table.axis]] by name
};

struct Faults {
  double modbus_timeout_percent = 0.0;     // no reply at all to this share of requests
  double modbus_exception_percent = 0.0;   // exception 4 (server device failure) instead
  int drop_connection_after_requests = 0;  // TCP: close the client after N requests (0 = off)
  double drop_connection_every_s = 0.0;    // TCP: close every client every T s (0 = off)
  std::string fault_axis;                  // raise this axis's fault bit half-way through a move
  int fault_on_move = 1;                   // … on its N-th move (1 = the first)
  std::string never_in_position_axis;      // this axis stops short and never reports in position
  double can_loss_percent = 0.0;           // frames not sent
  double can_corrupt_percent = 0.0;        // lines with bad hex or a wrong length
  double imu_stall_after_s = 0.0;          // stop emitting after T s of sim time (0 = off)
  double imu_stall_for_s = 0.0;            // … for D s (0 with after > 0: forever)
  double power_off_s = 2.0;                // SIGUSR1 power-cycles the stand: off this long
  double backlog_s = 0.0;                  // the adapter queues this much stream nobody read
};

struct SimConfig {
  uint64_t seed = 1;
  double imu_rate_hz = 1000.0;
  // How often the IMU's adapter hands the host what it has: a USB adapter every USB frame
  // (1 ms), a USB-serial bridge at its latency timer (FTDI's default: 16 ms).
  double delivery_ms = 1.0;
  double temperature_c = 25.0;
  bool slcan_timestamps = false;  // append the adapter's TTTT millisecond stamp
  bool slcan_wait_open = true;    // like an adapter: no frames before the host sends "O\r"
  TriadTruth accelerometer;
  TriadTruth gyroscope;
  TableTruth table;
  Faults faults;
};

// Parses [sim] from the whole standd.toml text; `name` is the file name used in messages.
// Throws calstand::LocatedError "FILE:LINE: sim.key: what" on a bad value or an unknown key.
SimConfig parse_sim_config(std::string_view toml_text, const std::string& name);
SimConfig load_sim_config(const std::string& path);

// The axis truth for a table axis, a default (perfect) one if [sim] does not name it.
const AxisTruth* find_axis_truth(const TableTruth& table, std::string_view name);

}  // namespace calstand::sim
