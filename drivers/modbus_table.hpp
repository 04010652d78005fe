#pragma once
// ModbusTable: the rotary table over Modbus TCP or RTU (libmodbus), with the register map of
// the config ([table] (docs/configuration.md), [[table.axis]], [table.heartbeat]).
//
// Per axis: target, encoder, optional rate, command and status registers, each with its own
// kind/type/word order/scale (protocol/register_codec.hpp does the packing, not libmodbus's
// float helpers). A move writes the target then command = move; a rate step writes the rate
// then command = rate; stop writes command = stop on every axis.
//
// Robustness: response timeout = timeout_ms (libmodbus's 500 ms default is too short for many
// drives); every transaction is tried up to retries + 1 times; a Modbus exception reply is
// not retried (the drive said no, and saying it again will not help); a transport failure
// (timeout, reset, bad CRC) reconnects before the next try. While the link is down, connect
// attempts back off from 200 ms doubling to 5 s, so a dead table costs little. As a second
// line behind the daemon's checks, move_to/start_rate refuse while the axis' interlock bit is
// configured and reads 0.
//
// Encoders with modulo_deg are unwrapped (EncoderUnwrap) and their axes' targets written
// modulo the same; reset_axis writes command.reset.
//
// Heartbeat and threading: every use of the libmodbus context holds one mutex for a single
// attempt of a transaction, never across the retries. service_heartbeat() may come from a
// heartbeat thread at any time, and a command that retries services a due heartbeat itself
// before each attempt: the counter is written at most one attempt (timeout_ms) late whatever
// the command path does. A heartbeat write is tried once per call with a response timeout of
// at most one period (a lost write is simply written again at the next call), so two lost
// writes do not add up to the drive's watchdog time. Everything else is called from one
// thread (the daemon's table worker).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "config/stand_config.hpp"
#include "drivers/encoder_unwrap.hpp"
#include "drivers/table_driver.hpp"

struct _modbus;

namespace calstand::drivers {

class ModbusTable final : public TableDriver {
 public:
  explicit ModbusTable(config::TableConfig config);
  ~ModbusTable() override;

  Result<void> connect() override;
  void disconnect() override;
  bool connected() const override { return link_up_; }

  Result<TableState> read_state() override;
  Result<void> move_to(int axis, double angle_deg) override;
  Result<void> start_rate(int axis, double rate_dps) override;
  Result<void> stop_all() override;
  Result<void> reset_axis(int axis) override;
  Result<void> service_heartbeat(int64_t now_ns) override;
  int64_t last_heartbeat_ok_ns() const override { return last_heartbeat_ok_ns_; }

  std::string describe() const override;
  uint64_t error_count() const override { return errors_; }

  // Single values, for probes and tests.
  Result<double> read_value(const protocol::RegisterSpec& spec);
  Result<void> write_value(const protocol::RegisterSpec& spec, double value);
  Result<AxisState> read_axis(int axis);
  uint16_t heartbeat_counter() const { return heartbeat_counter_; }

 private:
  using Clock = std::chrono::steady_clock;
  // Runs one libmodbus transaction with the retry/reconnect policy; `op` returns libmodbus's
  // return value (−1 on error, errno set). Locks mutex_ per attempt.
  template <typename Op>
  Result<void> transact(const std::string& what, Op&& op);
  // With mutex_ held:
  Result<void> open_link();
  Result<void> ensure_link();
  void close_link();
  bool heartbeat_due(int64_t now_ns) const;
  Result<void> heartbeat_attempt(int64_t now_ns);
  Result<void> check_axis(int axis) const;
  Result<uint16_t> read_status(int axis);
  Result<void> check_interlock(int axis, const char* what);

  config::TableConfig config_;
  std::mutex mutex_;  // the libmodbus context and the link state below
  _modbus* ctx_ = nullptr;
  std::atomic<bool> link_up_{false};
  Clock::time_point next_connect_{};
  std::chrono::milliseconds backoff_{0};
  std::atomic<uint64_t> errors_{0};
  uint16_t heartbeat_counter_ = 0;
  std::atomic<int64_t> last_heartbeat_ok_ns_{0};
  std::vector<std::optional<EncoderUnwrap>> unwrap_;  // per axis, where modulo_deg is set
};

}  // namespace calstand::drivers
