#pragma once
// The drive's Modbus register map ([table] (docs/configuration.md)) laid over the simulated table.
//
// Holding and input registers are two flat arrays indexed by address, sized to the highest
// configured register. Before every request the encoder and status registers are refreshed
// from the table (each refresh draws one encoder-noise sample per axis); after a write the
// written range is applied: the command register triggers move / rate / stop with the target
// or rate registers as they stand at that moment (or, with the reset code, clears a latched
// fault), the heartbeat register feeds the watchdog.
// A write that the drive cannot accept (an unknown command value) is refused before it lands
// with ILLEGAL DATA VALUE. Values are coded by protocol/register_codec.hpp.

#include <cstdint>
#include <span>
#include <vector>

#include "config/stand_config.hpp"
#include "sim_stand/table_model.hpp"

namespace calstand::sim {

class RegisterBank {
 public:
  // Throws std::invalid_argument for a register map the simulator cannot serve (coils,
  // overlapping registers); the message names the register.
  RegisterBank(const config::TableConfig& table, TableModel& model);

  std::vector<uint16_t>& holding() { return holding_; }
  std::vector<uint16_t>& input() { return input_; }

  void refresh();
  // 0 when the write may land, else the Modbus exception code.
  int check_write(uint16_t address, std::span<const uint16_t> values) const;
  // Called after the registers address … address + count − 1 took their new values.
  void apply_write(uint16_t address, uint16_t count);

  uint64_t encode_errors() const { return encode_errors_; }

 private:
  void put(const protocol::RegisterSpec& spec, double value);
  double get(const protocol::RegisterSpec& spec) const;
  std::vector<uint16_t>& bank(protocol::RegisterKind kind) {
    return kind == protocol::RegisterKind::input ? input_ : holding_;
  }
  const std::vector<uint16_t>& bank(protocol::RegisterKind kind) const {
    return kind == protocol::RegisterKind::input ? input_ : holding_;
  }

  const config::TableConfig& table_;
  TableModel& model_;
  std::vector<uint16_t> holding_, input_;
  uint64_t encode_errors_ = 0;
};

}  // namespace calstand::sim
