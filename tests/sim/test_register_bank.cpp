// The drive's register map over the simulated table, exercised the way a Modbus client
// would: write target words, write the command word, read encoder and status words back,
// all coded with protocol/register_codec.hpp as the config describes them.

#include <gtest/gtest.h>

#include <cmath>

#include "config/load_config.hpp"
#include "protocol/register_codec.hpp"
#include "sim_stand/register_bank.hpp"
#include "sim_stand/table_model.hpp"
#include "tests/sim/sim_toml.hpp"

namespace calstand::sim {
namespace {

using testing::kSimToml;

// config/sim.toml's reference stand has slip rings on both axes; these tests give the outer
// axis a travel of ±180° to see the drive refuse and fault at its limits.
config::StandConfig limited_outer() {
  auto c = config::load_stand_config(kSimToml);
  c.table.axes[0].continuous = false;
  c.table.axes[0].min_deg = -180.0;
  c.table.axes[0].max_deg = 180.0;
  return c;
}

class RegisterBankTest : public ::testing::Test {
 protected:
  RegisterBankTest()
      : stand_(limited_outer()),
        sim_(load_sim_config(kSimToml)),
        table_(stand_, sim_),
        bank_(stand_.table, table_) {}

  // A client write: check, land, apply — what the Modbus server does for 0x10.
  int write(const protocol::RegisterSpec& spec, double value) {
    auto w = protocol::encode_register_value(value, spec);
    EXPECT_TRUE(w.ok());
    std::vector<uint16_t> words(w->words.begin(), w->words.begin() + w->count);
    const int refused = bank_.check_write(spec.address, words);
    if (refused) return refused;
    for (size_t k = 0; k < words.size(); ++k) bank_.holding()[spec.address + k] = words[k];
    bank_.apply_write(spec.address, static_cast<uint16_t>(words.size()));
    return 0;
  }
  double read(const protocol::RegisterSpec& spec) {
    bank_.refresh();
    auto& b = spec.kind == protocol::RegisterKind::input ? bank_.input() : bank_.holding();
    auto v = protocol::decode_register_value(
        std::span<const uint16_t>(b).subspan(spec.address, protocol::register_count(spec.type)),
        spec);
    EXPECT_TRUE(v.ok());
    return *v;
  }
  uint16_t status(int axis) {
    bank_.refresh();
    const auto& s = stand_.table.axes[axis].status.reg;
    return (s.kind == protocol::RegisterKind::input ? bank_.input() : bank_.holding())[s.address];
  }
  void run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) table_.step(1e-3);
  }

  config::StandConfig stand_;
  SimConfig sim_;
  TableModel table_;
  RegisterBank bank_;
};

TEST_F(RegisterBankTest, MoveThroughRegistersAndReadTheEncoderBack) {
  const config::TableAxis& outer = stand_.table.axes[0];
  ASSERT_EQ(write(outer.target, 90.0), 0);
  run(0.5);
  EXPECT_EQ(table_.axis(0).mode(), AxisModel::Mode::hold);  // nothing moves before the command
  ASSERT_EQ(write(outer.command.reg, outer.command.move), 0);
  EXPECT_FALSE(protocol::register_bit(status(0), outer.status.in_position_bit));
  run(5.0);
  const uint16_t st = status(0);
  EXPECT_TRUE(protocol::register_bit(st, outer.status.in_position_bit));
  EXPECT_FALSE(protocol::register_bit(st, outer.status.fault_bit));
  EXPECT_TRUE(protocol::register_bit(st, *outer.status.interlock_ok_bit));
  // Encoder = true angle + 1″ noise, coded at 1e-5° per LSB: 5σ + one LSB.
  EXPECT_NEAR(read(outer.encoder), table_.axis(0).true_angle_deg(), 5.0 / 3600 + 1e-5);
  // … and the true angle is 90° + bias (45″) + random (15″ 1σ): 6σ.
  EXPECT_NEAR((read(outer.encoder) - 90.0) * 3600, 45.0, 90.0);
}

TEST_F(RegisterBankTest, RateAndStopThroughRegisters) {
  const config::TableAxis& inner = stand_.table.axes[1];
  ASSERT_TRUE(inner.rate.has_value());
  ASSERT_EQ(write(*inner.rate, 60.0), 0);
  ASSERT_EQ(write(inner.command.reg, inner.command.rate), 0);
  run(2.0);
  EXPECT_TRUE(protocol::register_bit(status(1), inner.status.in_position_bit));
  EXPECT_NEAR(table_.axis(1).true_rate_dps(), 60.0, 1e-9);
  ASSERT_EQ(write(inner.command.reg, inner.command.stop), 0);
  run(2.0);
  EXPECT_DOUBLE_EQ(table_.axis(1).true_rate_dps(), 0.0);
  EXPECT_TRUE(protocol::register_bit(status(1), inner.status.in_position_bit));
}

TEST_F(RegisterBankTest, UnknownCommandValueIsRefusedBeforeItLands) {
  const config::TableAxis& outer = stand_.table.axes[0];
  EXPECT_EQ(write(outer.command.reg, 7), 3);  // ILLEGAL DATA VALUE
  EXPECT_EQ(bank_.holding()[outer.command.reg.address], outer.command.stop);
}

TEST_F(RegisterBankTest, TargetAtTheLimitIsAcceptedThroughTheScaledRegister) {
  // max_deg = 180 coded at 1e-5°/LSB decodes to 180.00000000000003: still at the limit.
  const config::TableAxis& outer = stand_.table.axes[0];
  ASSERT_EQ(write(outer.target, outer.max_deg), 0);
  ASSERT_EQ(write(outer.command.reg, outer.command.move), 0);
  EXPECT_FALSE(protocol::register_bit(status(0), outer.status.fault_bit));
  EXPECT_EQ(table_.axis(0).mode(), AxisModel::Mode::move);
}

TEST_F(RegisterBankTest, TargetOutsideTheLimitsRaisesTheFaultBit) {
  const config::TableAxis& outer = stand_.table.axes[0];
  ASSERT_EQ(write(outer.target, outer.max_deg + 10), 0);
  ASSERT_EQ(write(outer.command.reg, outer.command.move), 0);
  EXPECT_TRUE(protocol::register_bit(status(0), outer.status.fault_bit));
}

TEST_F(RegisterBankTest, HeartbeatWatchStopsAndFaultsWhenTheCounterStops) {
  ASSERT_TRUE(stand_.table.heartbeat.has_value());
  const auto& hb = *stand_.table.heartbeat;
  const config::TableAxis& outer = stand_.table.axes[0];
  // A live counter keeps the table going.
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(write(hb.reg, k), 0);
    run(hb.period_ms / 1000.0);
  }
  EXPECT_FALSE(table_.heartbeat_tripped());
  ASSERT_EQ(write(outer.target, 170.0), 0);
  ASSERT_EQ(write(outer.command.reg, outer.command.move), 0);
  run(0.3);
  EXPECT_EQ(table_.axis(0).mode(), AxisModel::Mode::move);
  // Then it stops changing: after heartbeat_missed_periods periods the drive brakes, faults.
  run(sim_.table.heartbeat_missed_periods * hb.period_ms / 1000.0 + 0.01);
  EXPECT_TRUE(table_.heartbeat_tripped());
  EXPECT_TRUE(protocol::register_bit(status(0), outer.status.fault_bit));
  EXPECT_TRUE(protocol::register_bit(status(1), stand_.table.axes[1].status.fault_bit));
  run(3.0);
  EXPECT_LT(table_.axis(0).true_angle_deg(), 169.0);  // braked, never got there
  EXPECT_TRUE(protocol::register_bit(status(0), *outer.status.watchdog_bit));
  // The fault is latched: a live counter again and a stop command do not clear it, the
  // reset code does (and the watchdog bit with it).
  ASSERT_EQ(write(hb.reg, 100), 0);
  ASSERT_EQ(write(outer.command.reg, outer.command.stop), 0);
  EXPECT_TRUE(protocol::register_bit(status(0), outer.status.fault_bit));
  ASSERT_EQ(write(outer.command.reg, *outer.command.reset), 0);
  EXPECT_FALSE(protocol::register_bit(status(0), outer.status.fault_bit));
  EXPECT_FALSE(protocol::register_bit(status(0), *outer.status.watchdog_bit));
  EXPECT_TRUE(protocol::register_bit(status(1), stand_.table.axes[1].status.fault_bit));
}

// The inner axis's encoder counts one turn (modulo_deg = 360): the register reads the angle
// modulo 360, and its target register is taken within one turn, the short way round.
TEST_F(RegisterBankTest, ModuloEncoderReadsOneTurnAndTheTargetGoesTheShortWay) {
  const config::TableAxis& inner = stand_.table.axes[1];
  ASSERT_TRUE(inner.encoder_modulo_deg.has_value());
  ASSERT_EQ(write(*inner.rate, 100.0), 0);
  ASSERT_EQ(write(inner.command.reg, inner.command.rate), 0);
  run(5.0);  // more than a turn
  ASSERT_EQ(write(inner.command.reg, inner.command.stop), 0);
  run(2.0);
  const double truth = table_.axis(1).true_angle_deg();
  ASSERT_GT(truth, 360.0);
  const double reading = read(inner.encoder);
  EXPECT_GE(reading, 0.0);
  EXPECT_LT(reading, 360.0);
  EXPECT_NEAR(std::remainder(reading - truth, 360.0), 0.0, 0.01);
  // A target 10° ahead, written within one turn: the drive turns 10°, not 350° back.
  const double ahead = std::fmod(truth + 10.0, 360.0);
  ASSERT_EQ(write(inner.target, ahead), 0);
  ASSERT_EQ(write(inner.command.reg, inner.command.move), 0);
  run(3.0);
  EXPECT_NEAR(table_.axis(1).true_angle_deg() - truth, 10.0, 0.05);
}

TEST_F(RegisterBankTest, UnknownResetCodeIsRefusedAndTheResetCodeIsNot) {
  const config::TableAxis& outer = stand_.table.axes[0];
  ASSERT_TRUE(outer.command.reset.has_value());
  EXPECT_EQ(write(outer.command.reg, *outer.command.reset), 0);
  EXPECT_EQ(write(outer.command.reg, 77), 3);
}

}  // namespace
}  // namespace calstand::sim
