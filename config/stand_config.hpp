#pragma once
// standd.toml (docs/configuration.md) as one value. standd, standcal and sim_stand read the same
// file; the [sim] section belongs to sim_stand and is parsed there (sim_stand/sim_config.hpp).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calibration/reference.hpp"
#include "config/lab_config.hpp"
#include "protocol/can_signal_spec.hpp"
#include "protocol/register_spec.hpp"
#include "protocol/serial_frame_spec.hpp"

namespace calstand::config {

struct EulerKrylovDeg {
  double alpha_deg = 0.0, beta_deg = 0.0, gamma_deg = 0.0;
};

// How standd writes its log: text lines, or one JSON object a line (journald, log shippers).
enum class LogFormat { text, json };

struct DaemonConfig {
  std::string api = "unix:/run/standd/api.sock";  // "unix:PATH" or "tcp:HOST:PORT"
  std::string station = "stand-1";
  std::string token_file;  // required for tcp
  std::string state_dir = "/var/lib/standd";
  int64_t min_free_mb = 100;  // POST /v1/sessions answers 507 below this much free in state_dir
  std::vector<std::string> plans_dirs = {"/etc/standd/plans", "/usr/share/standd/plans"};
  LogFormat log_format = LogFormat::text;
  // The dashboard's files (docs/dashboard.md), served at `/`; "" turns the dashboard off.
  std::string www_dir = "/usr/share/standd/www";
};

struct StandGeometry {
  EulerKrylovDeg base;   // stand base w.r.t. ENU
  EulerKrylovDeg mount;  // IMU case on the innermost axis
};

struct AxisCommand {
  protocol::RegisterSpec reg;  // kind holding, type uint16
  uint16_t move = 1, rate = 2, stop = 0;
  // The value that clears a latched drive fault (POST /v1/stand/reset); none: standd cannot
  // clear this axis's faults, someone must at the drive.
  std::optional<uint16_t> reset;
};

struct AxisStatus {
  protocol::RegisterSpec reg;  // uint16
  int in_position_bit = 0;
  int fault_bit = 1;
  std::optional<int> interlock_ok_bit;  // motion only while it reads 1
  std::optional<int> watchdog_bit;      // 1: the drive's communication watchdog tripped
};

// The drive's acceleration when none is configured: low on purpose. Travel planning and the
// runtime guard use it for spin-up and braking distances, and a value below the drive's
// real one only overestimates them (docs/configuration.md).
inline constexpr double kDefaultMaxAccel_dps2 = 30.0;

struct TableAxis {
  std::string name;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit vector in the parent's frame
  // Soft limits of the travel. A continuous axis (slip rings) has none: ±infinity here.
  double min_deg = -180.0, max_deg = 180.0;
  bool continuous = false;
  double max_rate_dps = 0.0;
  double max_accel_dps2 = kDefaultMaxAccel_dps2;  // spin-up and braking, deg/s²
  protocol::RegisterSpec target;
  protocol::RegisterSpec encoder;
  // The encoder register reads the angle modulo this (0 ≤ reading < modulo); the driver
  // unwraps it into a continuous angle. Targets are then written modulo it as well.
  std::optional<double> encoder_modulo_deg;
  std::optional<protocol::RegisterSpec> rate;
  AxisCommand command;
  AxisStatus status;
};

struct Heartbeat {
  protocol::RegisterSpec reg;
  int period_ms = 500;
  // The drive's communication watchdog: it faults the axes once no new counter value came
  // for this long. Default 5 · period_ms. timeout_ms + period_ms must stay below it.
  int watchdog_ms = 2500;
};

enum class TableTransport { modbus_tcp, modbus_rtu };

struct TableConfig {
  TableTransport transport = TableTransport::modbus_tcp;
  std::string host = "127.0.0.1";
  int port = 502;
  std::string device;  // path or usb:VID:PID[:SERIAL]
  int baud = 115200;
  char parity = 'N';  // 'N', 'E', 'O'
  int unit_id = 1;
  int timeout_ms = 1000;
  int retries = 3;
  int poll_interval_ms = 50;
  double move_timeout_s = 120.0;
  std::vector<TableAxis> axes;  // outermost first
  std::optional<Heartbeat> heartbeat;
};

enum class ImuTransport { slcan, socketcan, serial };

// White-noise densities of the IMU, for plan-check's expected sigma (optional [imu.noise]).
// The standard deviation of a mean over T seconds is density / sqrt(T).
struct ImuNoise {
  double acc_density_mps2_per_rthz = 0.0;    // m/s²/√Hz (velocity random walk)
  double gyro_density_radps_per_rthz = 0.0;  // rad/s/√Hz (angle random walk)
};

struct ImuConfig {
  ImuTransport transport = ImuTransport::slcan;
  std::string device;     // slcan, serial: path or usb:VID:PID[:SERIAL]
  std::string interface;  // socketcan
  int baud = 115200;
  int can_bitrate = 1000000;
  // Serial transports: the least time between two reads of the line. Each read is a wakeup;
  // batching a few milliseconds of bytes into one keeps a 1 kHz IMU under 2 % of a core.
  double read_interval_ms = 10.0;
  uint32_t sample_frame = 0;  // CAN id whose arrival completes a sample
  std::string dbc;            // optional DBC file supplying signals
  int dbc_line = 0;           // where imu.dbc is set, for messages about the DBC's signals
  std::vector<protocol::CanSignalSpec> signals;  // [[imu.signal]] as written
  // The merged map (config/can_signal_map.hpp) once load_stand_config has read the DBC;
  // unset after parse_stand_config alone.
  std::optional<std::vector<protocol::CanSignalSpec>> resolved_signals;
  std::optional<protocol::SerialFrameSpec> serial_frame;
  std::optional<ImuNoise> noise;
};

struct StandConfig {
  std::string source_path;  // the file it came from, for messages
  DaemonConfig daemon;
  calibration::Site site;
  StandGeometry stand;
  TableConfig table;
  ImuConfig imu;
  LabConfig lab;  // [lab]: the lab database (optional)
};

}  // namespace calstand::config
