#include "sim_stand/register_bank.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "protocol/register_codec.hpp"

namespace calstand::sim {
namespace {

using protocol::RegisterKind;
using protocol::RegisterSpec;

bool overlaps(const RegisterSpec& spec, uint16_t address, size_t count) {
  const int n = protocol::register_count(spec.type);
  return spec.kind == RegisterKind::holding && address < spec.address + n &&
         spec.address < address + count;
}

constexpr int kIllegalDataValue = 3;

}  // namespace

RegisterBank::RegisterBank(const config::TableConfig& table, TableModel& model)
    : table_(table), model_(model) {
  size_t holding_size = 0, input_size = 0;
  std::map<std::pair<int, int>, std::string> used;  // (kind, address) → who
  auto add = [&](const RegisterSpec& spec, const std::string& who) {
    if (spec.kind != RegisterKind::holding && spec.kind != RegisterKind::input) {
      throw std::invalid_argument(who + ": the simulator serves holding and input registers only");
    }
    const int n = protocol::register_count(spec.type);
    for (int k = 0; k < n; ++k) {
      auto key = std::make_pair(static_cast<int>(spec.kind), spec.address + k);
      auto [it, fresh] = used.emplace(key, who);
      if (!fresh) {
        throw std::invalid_argument(who + ": register " + std::to_string(spec.address + k) +
                                    " is also " + it->second);
      }
    }
    size_t& size = spec.kind == RegisterKind::input ? input_size : holding_size;
    size = std::max(size, static_cast<size_t>(spec.address) + n);
  };
  for (const config::TableAxis& a : table.axes) {
    const std::string p = "table.axis " + a.name + ".";
    add(a.target, p + "target");
    add(a.encoder, p + "encoder");
    if (a.rate) add(*a.rate, p + "rate");
    add(a.command.reg, p + "command");
    add(a.status.reg, p + "status");
  }
  if (table.heartbeat) add(table.heartbeat->reg, "table.heartbeat");
  holding_.assign(std::max<size_t>(holding_size, 1), 0);
  input_.assign(std::max<size_t>(input_size, 1), 0);
  refresh();
}

void RegisterBank::put(const RegisterSpec& spec, double value) {
  Result<protocol::RegisterWords> w = protocol::encode_register_value(value, spec);
  if (!w) {
    ++encode_errors_;  // out of the type's range: the register keeps its last value
    return;
  }
  std::vector<uint16_t>& b = bank(spec.kind);
  for (int k = 0; k < w->count; ++k) b[spec.address + k] = w->words[k];
}

double RegisterBank::get(const RegisterSpec& spec) const {
  const std::vector<uint16_t>& b = bank(spec.kind);
  const auto regs =
      std::span<const uint16_t>(b).subspan(spec.address, protocol::register_count(spec.type));
  Result<double> v = protocol::decode_register_value(regs, spec);
  return v ? *v : std::numeric_limits<double>::quiet_NaN();
}

void RegisterBank::refresh() {
  for (int i = 0; i < model_.axis_count(); ++i) {
    const config::TableAxis& a = table_.axes[i];
    AxisModel& axis = model_.axis(i);
    put(a.encoder, axis.encoder_deg());
    uint16_t status = 0;
    status = protocol::with_register_bit(status, a.status.in_position_bit, axis.in_position());
    status = protocol::with_register_bit(status, a.status.fault_bit, axis.fault());
    if (a.status.interlock_ok_bit) {
      status = protocol::with_register_bit(status, *a.status.interlock_ok_bit, true);
    }
    if (a.status.watchdog_bit) {
      status = protocol::with_register_bit(status, *a.status.watchdog_bit, axis.watchdog());
    }
    bank(a.status.reg.kind)[a.status.reg.address] = status;
  }
}

int RegisterBank::check_write(uint16_t address, std::span<const uint16_t> values) const {
  for (const config::TableAxis& a : table_.axes) {
    const RegisterSpec& c = a.command.reg;
    if (!overlaps(c, address, values.size())) continue;
    const uint16_t v = values[c.address - address];
    if (v != a.command.move && v != a.command.rate && v != a.command.stop &&
        !(a.command.reset && v == *a.command.reset)) {
      return kIllegalDataValue;
    }
    if (v == a.command.rate && v != a.command.stop && !a.rate) return kIllegalDataValue;
  }
  return 0;
}

void RegisterBank::apply_write(uint16_t address, uint16_t count) {
  if (table_.heartbeat && overlaps(table_.heartbeat->reg, address, count)) {
    model_.heartbeat(holding_[table_.heartbeat->reg.address]);
  }
  for (int i = 0; i < model_.axis_count(); ++i) {
    const config::TableAxis& a = table_.axes[i];
    if (!overlaps(a.command.reg, address, count)) continue;
    const uint16_t v = holding_[a.command.reg.address];
    AxisModel& axis = model_.axis(i);
    // stop first: a map where two commands share a value reads it as the safe one.
    if (v == a.command.stop) {
      axis.command_stop();
    } else if (a.command.reset && v == *a.command.reset) {
      axis.command_reset();
    } else if (v == a.command.move) {
      axis.command_move(get(a.target));
    } else if (v == a.command.rate && a.rate) {
      axis.command_rate(get(*a.rate));
    }
  }
  refresh();
}

}  // namespace calstand::sim
