#include "drivers/modbus_table.hpp"

#include <modbus/modbus.h>

#include <cerrno>
#include <cstring>

#include "drivers/byte_stream.hpp"
#include "drivers/serial_port.hpp"
#include "protocol/register_codec.hpp"

namespace calstand::drivers {

namespace {

using protocol::RegisterKind;
using protocol::RegisterSpec;

constexpr std::chrono::milliseconds kBackoffMin{200};
constexpr std::chrono::milliseconds kBackoffMax{5000};

bool is_exception(int err) { return err > MODBUS_ENOBASE && err <= EMBXGTAR; }

std::string where(const RegisterSpec& s) {
  return protocol::to_string(s.kind) + " register " + std::to_string(s.address);
}

}  // namespace

ModbusTable::ModbusTable(config::TableConfig config) : config_(std::move(config)) {
  for (const config::TableAxis& a : config_.axes) {
    if (a.encoder_modulo_deg)
      unwrap_.emplace_back(
          EncoderUnwrap(*a.encoder_modulo_deg, a.min_deg, a.max_deg, a.continuous));
    else
      unwrap_.emplace_back(std::nullopt);
  }
}

ModbusTable::~ModbusTable() {
  std::lock_guard lock(mutex_);
  close_link();
}

std::string ModbusTable::describe() const {
  if (config_.transport == config::TableTransport::modbus_tcp) {
    return "modbus-tcp " + config_.host + ":" + std::to_string(config_.port) + " unit " +
           std::to_string(config_.unit_id);
  }
  return "modbus-rtu " + config_.device + " " + std::to_string(config_.baud) + " " +
         config_.parity + " unit " + std::to_string(config_.unit_id);
}

void ModbusTable::close_link() {
  if (ctx_) {
    modbus_close(ctx_);
    modbus_free(ctx_);
    ctx_ = nullptr;
  }
  link_up_ = false;
}

Result<void> ModbusTable::open_link() {
  close_link();
  if (config_.transport == config::TableTransport::modbus_tcp) {
    ctx_ = modbus_new_tcp(config_.host.c_str(), config_.port);
  } else {
    auto path = resolve_device(config_.device);
    if (!path) return path.error();
    ctx_ = modbus_new_rtu(path->c_str(), config_.baud, config_.parity, 8, 1);
  }
  if (!ctx_) return Error{describe() + ": " + modbus_strerror(errno)};
  const int ms = config_.timeout_ms > 0 ? config_.timeout_ms : 1000;
  modbus_set_response_timeout(ctx_, static_cast<uint32_t>(ms / 1000),
                              static_cast<uint32_t>(ms % 1000) * 1000u);
  if (modbus_set_slave(ctx_, config_.unit_id) != 0) {
    const std::string err = modbus_strerror(errno);
    close_link();
    return Error{describe() + ": unit id: " + err};
  }
  if (modbus_connect(ctx_) != 0) {
    const std::string err = modbus_strerror(errno);
    close_link();
    return Error{describe() + ": connect: " + err};
  }
  link_up_ = true;
  return success();
}

Result<void> ModbusTable::ensure_link() {
  if (link_up_) return success();
  const auto now = Clock::now();
  if (backoff_.count() > 0 && now < next_connect_) {
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_connect_ - now);
    return Error{describe() + ": link down, next connect attempt in " +
                 std::to_string(wait.count()) + " ms"};
  }
  auto ok = open_link();
  if (!ok) {
    ++errors_;
    backoff_ = backoff_.count() == 0 ? kBackoffMin : std::min(backoff_ * 2, kBackoffMax);
    next_connect_ = Clock::now() + backoff_;
    return ok;
  }
  backoff_ = std::chrono::milliseconds{0};
  return success();
}

Result<void> ModbusTable::connect() {
  {
    std::lock_guard lock(mutex_);
    if (auto ok = ensure_link(); !ok) return ok;
  }
  // Configured means states are readable: prove it.
  auto state = read_state();
  if (!state) return state.error();
  return success();
}

void ModbusTable::disconnect() {
  std::lock_guard lock(mutex_);
  close_link();
  backoff_ = std::chrono::milliseconds{0};
  // A limited axis is placed by its travel again after the link was down.
  for (auto& u : unwrap_)
    if (u) u->forget();
}

template <typename Op>
Result<void> ModbusTable::transact(const std::string& what, Op&& op) {
  std::string last;
  const int attempts = 1 + (config_.retries > 0 ? config_.retries : 0);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    std::lock_guard lock(mutex_);
    // A heartbeat that fell due goes first: the drive's watchdog must not wait for retries.
    const int64_t now = monotonic_ns();
    if (heartbeat_due(now)) (void)heartbeat_attempt(now);
    // A link dropped by the previous try is reopened at once; one that fails to reopen
    // backs off, and the remaining tries then fail fast instead of hammering a dead table.
    if (auto ok = ensure_link(); !ok) {
      last = ok.error().message;
      continue;
    }
    if (op(ctx_) >= 0) return success();
    const int err = errno;
    ++errors_;
    last = modbus_strerror(err);
    if (is_exception(err)) return Error{describe() + ": " + what + ": Modbus exception: " + last};
    // A transport failure: drop stale bytes and the link, reconnect on the next try.
    if (config_.transport == config::TableTransport::modbus_rtu) modbus_flush(ctx_);
    close_link();
  }
  return Error{describe() + ": " + what + ": " + last + " (" + std::to_string(attempts) +
               (attempts == 1 ? " attempt)" : " attempts)")};
}

Result<double> ModbusTable::read_value(const RegisterSpec& spec) {
  std::array<uint16_t, 2> regs{};
  const int n = protocol::register_count(spec.type);
  if (spec.kind == RegisterKind::coil || spec.kind == RegisterKind::discrete_input) {
    uint8_t bit = 0;
    auto ok = transact("read " + where(spec), [&](modbus_t* c) {
      return spec.kind == RegisterKind::coil ? modbus_read_bits(c, spec.address, 1, &bit)
                                             : modbus_read_input_bits(c, spec.address, 1, &bit);
    });
    if (!ok) return ok.error();
    return protocol::decode_bit(bit) ? 1.0 : 0.0;
  }
  auto ok = transact("read " + where(spec), [&](modbus_t* c) {
    return spec.kind == RegisterKind::input
               ? modbus_read_input_registers(c, spec.address, n, regs.data())
               : modbus_read_registers(c, spec.address, n, regs.data());
  });
  if (!ok) return ok.error();
  auto v = protocol::decode_register_value(
      std::span<const uint16_t>(regs.data(), static_cast<size_t>(n)), spec);
  if (!v) return Error{describe() + ": " + v.error().message};
  return *v;
}

Result<void> ModbusTable::write_value(const RegisterSpec& spec, double value) {
  if (spec.kind == RegisterKind::input || spec.kind == RegisterKind::discrete_input) {
    return Error{where(spec) + " is read-only"};
  }
  if (spec.kind == RegisterKind::coil) {
    return transact("write " + where(spec), [&](modbus_t* c) {
      return modbus_write_bit(c, spec.address, value != 0.0 ? 1 : 0);
    });
  }
  auto words = protocol::encode_register_value(value, spec);
  if (!words) return Error{describe() + ": " + where(spec) + ": " + words.error().message};
  return transact("write " + where(spec), [&](modbus_t* c) {
    return words->count == 1 ? modbus_write_register(c, spec.address, words->words[0])
                             : modbus_write_registers(c, spec.address, 2, words->words.data());
  });
}

Result<void> ModbusTable::check_axis(int axis) const {
  if (axis < 0 || axis >= static_cast<int>(config_.axes.size())) {
    return Error{"no table axis " + std::to_string(axis)};
  }
  return success();
}

Result<uint16_t> ModbusTable::read_status(int axis) {
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  RegisterSpec status = a.status.reg;  // a bit field: the raw word, whatever scale says
  status.type = protocol::RegisterType::uint16;
  status.scale = 1.0;
  auto st = read_value(status);
  if (!st) return Error{a.name + " status: " + st.error().message};
  return static_cast<uint16_t>(*st);
}

Result<AxisState> ModbusTable::read_axis(int axis) {
  if (auto ok = check_axis(axis); !ok) return ok.error();
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  AxisState s;
  auto enc = read_value(a.encoder);
  if (!enc) return Error{a.name + " encoder: " + enc.error().message};
  s.encoder_t_ns = monotonic_ns();
  auto& unwrap = unwrap_[static_cast<size_t>(axis)];
  s.encoder_deg = unwrap ? unwrap->unwrap(*enc) : *enc;
  auto st = read_status(axis);
  if (!st) return st.error();
  s.status_raw = *st;
  s.in_position = protocol::register_bit(s.status_raw, a.status.in_position_bit);
  s.fault = protocol::register_bit(s.status_raw, a.status.fault_bit);
  s.interlock_ok = !a.status.interlock_ok_bit ||
                   protocol::register_bit(s.status_raw, *a.status.interlock_ok_bit);
  s.watchdog =
      a.status.watchdog_bit && protocol::register_bit(s.status_raw, *a.status.watchdog_bit);
  return s;
}

Result<void> ModbusTable::check_interlock(int axis, const char* what) {
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  if (!a.status.interlock_ok_bit) return success();
  auto st = read_status(axis);
  if (!st) return st.error();
  if (!protocol::register_bit(*st, *a.status.interlock_ok_bit)) {
    return Error{a.name + ": interlock open, " + what + " refused"};
  }
  return success();
}

Result<TableState> ModbusTable::read_state() {
  TableState state;
  for (int i = 0; i < static_cast<int>(config_.axes.size()); ++i) {
    auto a = read_axis(i);
    if (!a) return a.error();
    state.axes.push_back(*a);
  }
  return state;
}

Result<void> ModbusTable::move_to(int axis, double angle_deg) {
  if (auto ok = check_axis(axis); !ok) return ok;
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  // A single-turn drive counts its target within one turn, like its encoder.
  const auto& unwrap = unwrap_[static_cast<size_t>(axis)];
  const double written = unwrap ? unwrap->wrap(angle_deg) : angle_deg;
  // A target the register cannot hold is refused before anything goes out.
  if (auto w = protocol::encode_register_value(written, a.target); !w) {
    return Error{a.name + " target: " + w.error().message};
  }
  if (auto ok = check_interlock(axis, "move"); !ok) return ok;
  if (auto ok = write_value(a.target, written); !ok)
    return Error{a.name + " target: " + ok.error().message};
  if (auto ok = write_value(a.command.reg, a.command.move); !ok) {
    return Error{a.name + " command: " + ok.error().message};
  }
  return success();
}

Result<void> ModbusTable::start_rate(int axis, double rate_dps) {
  if (auto ok = check_axis(axis); !ok) return ok;
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  if (!a.rate) return Error{a.name + ": no rate register configured, rate mode unavailable"};
  if (auto w = protocol::encode_register_value(rate_dps, *a.rate); !w) {
    return Error{a.name + " rate: " + w.error().message};
  }
  if (auto ok = check_interlock(axis, "rate step"); !ok) return ok;
  if (auto ok = write_value(*a.rate, rate_dps); !ok)
    return Error{a.name + " rate: " + ok.error().message};
  if (auto ok = write_value(a.command.reg, a.command.rate); !ok) {
    return Error{a.name + " command: " + ok.error().message};
  }
  return success();
}

Result<void> ModbusTable::stop_all() {
  std::string failures;
  for (const config::TableAxis& a : config_.axes) {
    if (auto ok = write_value(a.command.reg, a.command.stop); !ok) {
      failures += (failures.empty() ? "" : "; ") + a.name + ": " + ok.error().message;
    }
  }
  if (!failures.empty()) return Error{"stop failed: " + failures};
  return success();
}

Result<void> ModbusTable::reset_axis(int axis) {
  if (auto ok = check_axis(axis); !ok) return ok;
  const config::TableAxis& a = config_.axes[static_cast<size_t>(axis)];
  if (!a.command.reset) return Error{a.name + ": no command.reset value configured"};
  if (auto ok = write_value(a.command.reg, *a.command.reset); !ok)
    return Error{a.name + " reset: " + ok.error().message};
  return success();
}

bool ModbusTable::heartbeat_due(int64_t now_ns) const {
  if (!config_.heartbeat) return false;
  const int64_t period_ns = int64_t{config_.heartbeat->period_ms} * 1'000'000;
  const int64_t last = last_heartbeat_ok_ns_;
  return last == 0 || now_ns - last >= period_ns;
}

// One write of the next counter value, with a response timeout of at most one period.
Result<void> ModbusTable::heartbeat_attempt(int64_t now_ns) {
  if (auto ok = ensure_link(); !ok) return Error{"heartbeat: " + ok.error().message};
  const auto next = static_cast<uint16_t>(heartbeat_counter_ + 1);
  const int timeout_ms = std::min(config_.timeout_ms, std::max(50, config_.heartbeat->period_ms));
  modbus_set_response_timeout(ctx_, static_cast<uint32_t>(timeout_ms / 1000),
                              static_cast<uint32_t>(timeout_ms % 1000) * 1000u);
  const int rc = modbus_write_register(ctx_, config_.heartbeat->reg.address, next);
  const int err = errno;
  const int ms = config_.timeout_ms > 0 ? config_.timeout_ms : 1000;
  modbus_set_response_timeout(ctx_, static_cast<uint32_t>(ms / 1000),
                              static_cast<uint32_t>(ms % 1000) * 1000u);
  if (rc < 0) {
    ++errors_;
    if (!is_exception(err)) {
      if (config_.transport == config::TableTransport::modbus_rtu) modbus_flush(ctx_);
      close_link();
    }
    return Error{"heartbeat: " + describe() + ": " + modbus_strerror(err)};
  }
  heartbeat_counter_ = next;
  last_heartbeat_ok_ns_ = now_ns;
  return success();
}

Result<void> ModbusTable::service_heartbeat(int64_t now_ns) {
  std::lock_guard lock(mutex_);
  if (!heartbeat_due(now_ns)) return success();
  return heartbeat_attempt(now_ns);
}

}  // namespace calstand::drivers
