#include "test_support/fake_table_driver.hpp"

#include <cmath>

namespace calstand::drivers {

FakeTableDriver::FakeTableDriver(const config::TableConfig& config,
                                 std::shared_ptr<FakeStand> stand, FakeTableFaults faults)
    : config_(config),
      stand_(std::move(stand)),
      faults_(faults),
      interlock_open_(faults.interlock_open) {
  for (const config::TableAxis& a : config_.axes) {
    if (a.encoder_modulo_deg)
      unwrap_.emplace_back(
          EncoderUnwrap(*a.encoder_modulo_deg, a.min_deg, a.max_deg, a.continuous));
    else
      unwrap_.emplace_back(std::nullopt);
  }
}

void FakeTableDriver::power_off_for(int64_t off_ms) {
  power_cycled_ = false;
  off_until_ns_ = monotonic_now_ns() + off_ms * 1'000'000;
}

Result<void> FakeTableDriver::connect() {
  if (monotonic_now_ns() < off_until_ns_) {
    ++errors_;
    return Error{"fake table: connection refused (powered off)"};
  }
  if (faults_.fail_connect) {
    ++errors_;
    return Error{"fake table: connection refused"};
  }
  connected_ = true;
  return success();
}

void FakeTableDriver::disconnect() {
  connected_ = false;
  for (auto& u : unwrap_)
    if (u) u->forget();
}

Result<void> FakeTableDriver::link_check() {
  if (!connected_) return Error{"fake table: not connected"};
  if (monotonic_now_ns() < off_until_ns_) {
    ++errors_;
    return Error{"fake table: no answer (powered off)"};
  }
  if (!power_cycled_.exchange(true)) stand_->power_cycle(monotonic_now_ns());
  if (link_lost_) {
    ++errors_;
    return Error{"fake table: link lost (injected)"};
  }
  return success();
}

Result<TableState> FakeTableDriver::read_state() {
  const uint64_t n = ++reads_;
  if (faults_.link_lost_at && n >= *faults_.link_lost_at) link_lost_ = true;
  if (auto ok = link_check(); !ok) return ok.error();
  if (faults_.fail_read_at && n == *faults_.fail_read_at) {
    ++errors_;
    return Error{"fake table: read timed out (injected at read " + std::to_string(n) + ")"};
  }
  if (faults_.fault_bit_at && n == *faults_.fault_bit_at)
    stand_->raise_fault(0, monotonic_now_ns());
  TableState state;
  const int64_t t_read = monotonic_now_ns();
  const auto readings = stand_->read(t_read);
  for (size_t i = 0; i < readings.size(); ++i) {
    AxisState a;
    a.encoder_t_ns = t_read;
    auto& unwrap = unwrap_[i];
    a.encoder_deg =
        unwrap ? unwrap->unwrap(unwrap->wrap(readings[i].angle_deg)) : readings[i].angle_deg;
    a.in_position = readings[i].in_position;
    a.fault = readings[i].fault;
    a.watchdog = readings[i].watchdog && config_.axes[i].status.watchdog_bit.has_value();
    a.interlock_ok = !(i == 0 && interlock_open_);
    a.status_raw = static_cast<uint16_t>((a.in_position ? 1u : 0u) | (a.fault ? 2u : 0u) |
                                         (a.interlock_ok ? 4u : 0u) | (a.watchdog ? 8u : 0u));
    state.axes.push_back(a);
  }
  return state;
}

Result<void> FakeTableDriver::move_to(int axis, double angle_deg) {
  if (auto ok = link_check(); !ok) return ok.error();
  if (axis < 0 || axis >= static_cast<int>(config_.axes.size()))
    return Error{"fake table: no axis " + std::to_string(axis)};
  ++moves_;
  const auto& unwrap = unwrap_[static_cast<size_t>(axis)];
  // A single-turn drive gets its target within one turn and resolves it itself.
  const double target =
      unwrap ? stand_->resolve_modulo_target(axis, unwrap->wrap(angle_deg), unwrap->modulo_deg())
             : angle_deg;
  stand_->command_move(axis, target, monotonic_now_ns());
  return success();
}

Result<void> FakeTableDriver::start_rate(int axis, double rate_dps) {
  if (auto ok = link_check(); !ok) return ok.error();
  if (axis < 0 || axis >= static_cast<int>(config_.axes.size()))
    return Error{"fake table: no axis " + std::to_string(axis)};
  ++moves_;
  stand_->command_rate(axis, rate_dps, monotonic_now_ns());
  return success();
}

Result<void> FakeTableDriver::stop_all() {
  ++stops_;
  // A real drive brakes even if our link is gone only when its watchdog fires; the fake
  // models the command reaching the drive whenever the link is up.
  if (auto ok = link_check(); !ok) return ok.error();
  for (size_t i = 0; i < config_.axes.size(); ++i)
    stand_->command_stop(static_cast<int>(i), monotonic_now_ns());
  return success();
}

Result<void> FakeTableDriver::reset_axis(int axis) {
  if (auto ok = link_check(); !ok) return ok.error();
  if (axis < 0 || axis >= static_cast<int>(config_.axes.size()))
    return Error{"fake table: no axis " + std::to_string(axis)};
  if (!config_.axes[static_cast<size_t>(axis)].command.reset)
    return Error{config_.axes[static_cast<size_t>(axis)].name +
                 ": no command.reset value configured"};
  ++resets_;
  stand_->command_reset(axis, monotonic_now_ns());
  return success();
}

Result<void> FakeTableDriver::service_heartbeat(int64_t now_ns) {
  if (!config_.heartbeat) return success();
  std::lock_guard lock(heartbeat_mutex_);
  if (now_ns - last_heartbeat_ns_ < int64_t{config_.heartbeat->period_ms} * 1'000'000)
    return success();
  if (auto ok = link_check(); !ok) return ok.error();
  last_heartbeat_ns_ = now_ns;
  const uint64_t n = ++heartbeats_;
  if (heartbeat_lost_ || (faults_.heartbeat_lost_at && n >= *faults_.heartbeat_lost_at)) {
    ++errors_;
    return Error{"fake table: heartbeat write timed out (injected)"};
  }
  stand_->heartbeat(now_ns);
  last_heartbeat_ok_ns_ = now_ns;
  return success();
}

}  // namespace calstand::drivers
