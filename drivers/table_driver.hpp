#pragma once
// TableDriver: the rotary table as the daemon needs it, whatever the transport.
//
// Lifecycle (as in ros2_control): constructed = nothing open; connect() ok = configured (link
// up, state readable); motion commands are accepted only while configured, and the caller
// (the daemon's table worker) checks soft limits and the interlock before it calls them.
// All calls block for at most timeout_ms · (retries + 1) and are made from one thread (the
// daemon's table thread), with one exception: service_heartbeat() and last_heartbeat_ok_ns()
// may also be called from a heartbeat thread at the same time, so that the drive's watchdog
// sees its counter whatever the command path is doing; implementations make that safe (a
// libmodbus context is not thread-safe: ModbusTable serialises transactions and lets the
// heartbeat in between two attempts of a retried command). Errors come back as values, never
// as exceptions.
//
// Angles are continuous: an encoder that reads modulo 360 is unwrapped by the driver
// (encoder_unwrap.hpp), and a target is written the way the register counts it.

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace calstand::drivers {

struct AxisState {
  double encoder_deg = 0.0;
  int64_t encoder_t_ns = 0;  // CLOCK_MONOTONIC when the encoder was read (0: unknown)
  bool in_position = false;
  bool fault = false;
  bool interlock_ok = true;  // true where the axis has no interlock bit
  bool watchdog = false;     // the drive reports its communication watchdog tripped (if it can)
  uint16_t status_raw = 0;
};

struct TableState {
  std::vector<AxisState> axes;  // in config order, outermost first
};

class TableDriver {
 public:
  virtual ~TableDriver() = default;
  TableDriver(const TableDriver&) = delete;
  TableDriver& operator=(const TableDriver&) = delete;

  virtual Result<void> connect() = 0;
  virtual void disconnect() = 0;
  virtual bool connected() const = 0;

  virtual Result<TableState> read_state() = 0;
  // Write the target then command = move, for each axis given (index into config axes).
  virtual Result<void> move_to(int axis, double angle_deg) = 0;
  // Write the rate then command = rate.
  virtual Result<void> start_rate(int axis, double rate_dps) = 0;
  // command = stop on every axis; tries every axis even when one fails.
  virtual Result<void> stop_all() = 0;
  // command = reset (the config's command.reset) on one axis: clears a latched drive fault.
  // An error when the axis has no reset value configured.
  virtual Result<void> reset_axis(int axis) = 0;
  // Bump the heartbeat counter if the config has one and its period is due; cheap otherwise.
  // Thread-safe against the other calls (see above).
  virtual Result<void> service_heartbeat(int64_t now_ns) = 0;
  // CLOCK_MONOTONIC time of the last heartbeat the drive accepted; 0 before the first (or
  // without a heartbeat). Thread-safe.
  virtual int64_t last_heartbeat_ok_ns() const = 0;

  virtual std::string describe() const = 0;  // "modbus-tcp 127.0.0.1:1502 unit 1"
  virtual uint64_t error_count() const = 0;  // transport errors since start, for /metrics

 protected:
  TableDriver() = default;
};

}  // namespace calstand::drivers
