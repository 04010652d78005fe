// The determinism contract (docs/simulator.md): the IMU bytes are a pure function of
// (seed, sample index, table trajectory) — commands at the same sample indices give the same
// bytes, however often the encoders were read in between; and a moving table shows up in the
// stream as the physics says (gyro reads the commanded rate about the spun axis).

#include <gtest/gtest.h>

#include <cmath>

#include "calibration/attitude.hpp"
#include "config/load_config.hpp"
#include "protocol/register_codec.hpp"
#include "sim_stand/sim_core.hpp"
#include "tests/sim/sim_toml.hpp"

namespace calstand::sim {
namespace {

using testing::kSimToml;

void write(RegisterBank& bank, const protocol::RegisterSpec& spec, double value) {
  auto w = protocol::encode_register_value(value, spec);
  ASSERT_TRUE(w.ok());
  for (int k = 0; k < w->count; ++k) bank.holding()[spec.address + k] = w->words[k];
  bank.apply_write(spec.address, static_cast<uint16_t>(w->count));
}

// 3 s at 1 kHz: a move of the outer axis at sample 200, a rate step of the inner at 1500.
// polls_per_sample encoder refreshes happen between samples (they draw encoder noise).
std::string run(const config::StandConfig& stand, const SimConfig& sim, int polls_per_sample,
                Eigen::Vector3d* gyro_mean_at_rate = nullptr) {
  SimCore core(stand, sim, stand.imu.signals);
  const config::TableAxis& outer = stand.table.axes[0];
  const config::TableAxis& inner = stand.table.axes[1];
  std::string out;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int k = 0; k < 3000; ++k) {
    if (k == 200) {
      write(core.bank(), outer.target, 45.0);
      write(core.bank(), outer.command.reg, outer.command.move);
    }
    if (k == 1500) {
      write(core.bank(), *inner.rate, 60.0);
      write(core.bank(), inner.command.reg, inner.command.rate);
    }
    for (int p = 0; p < polls_per_sample; ++p) core.bank().refresh();
    const ImuSample s = core.advance();
    core.stream().append_slcan(s, out);
    if (k >= 2500) {  // at rate by then (ramp 0.5 s)
      sum += s.gyro_radps;
      ++n;
    }
  }
  if (gyro_mean_at_rate) *gyro_mean_at_rate = sum / n;
  return out;
}

TEST(SimCore, SameCommandsAtTheSameSamplesGiveTheSameBytes) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  const SimConfig sim = load_sim_config(kSimToml);
  const std::string a = run(stand, sim, 0);
  const std::string b = run(stand, sim, 3);  // encoders polled three times a sample
  EXPECT_EQ(a, b);
  SimConfig other = sim;
  other.seed += 1;
  EXPECT_NE(a, run(stand, other, 0));
}

TEST(SimCore, GyroSeesTheTableRateAboutTheSpunAxis) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  const SimConfig sim = load_sim_config(kSimToml);
  Eigen::Vector3d gyro;
  run(stand, sim, 0, &gyro);
  // Spinning about the inner axis: ω_body = 60°/s · inner axis (mount identity) + A·Ω_enu,
  // seen through (I + M) and B. A·Ω_enu (≤ 7.3e-5 rad/s) changes during the spin and is
  // bounded by its magnitude; the mean of 500 samples has white σ/√n = 1.2e-4 rad/s.
  const Eigen::Vector3d w_table =
      60.0 * calibration::kDegToRad * stand.table.axes[1].axis.normalized();
  const Eigen::Vector3d expected =
      (Eigen::Matrix3d::Identity() + sim.gyroscope.M) * w_table + sim.gyroscope.B;
  const double white_sd = sim.gyroscope.white * std::sqrt(sim.imu_rate_hz);
  const double tol =
      4 * white_sd / std::sqrt(500.0) + 7.3e-5 * 1.03 + 4 * sim.gyroscope.bias_instability;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(gyro[i], expected[i], tol) << "axis " << i;
}

}  // namespace
}  // namespace calstand::sim
