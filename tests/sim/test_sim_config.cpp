// [sim] parsing: values land where they belong, and every bad value is a located error
// naming the file, the line and the key.

#include <gtest/gtest.h>

#include <string>

#include "common/located_error.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_sim_config(text, "t.toml");
  } catch (const LocatedError& e) {
    return e.what();
  }
  return "";
}

TEST(SimConfig, ReadsEveryTable) {
  const SimConfig c = parse_sim_config(R"(
[daemon]
station = "x"
[sim]
seed = 42
imu_rate_hz = 500
[sim.accelerometer]
bias = [0.1, -0.2, 0.3]
scale_error = [0.01, 0.02, 0.03]
nonorthogonality = {xy = 0.002, xz = 0.004, yz = -0.006}
white = 1e-4
[sim.gyroscope]
misalignment = [[0.01, 0.001, 0], [0, 0.02, 0], [0.003, 0, 0.03]]
[sim.table]
max_accel_dps2 = 50
[[sim.table.axis]]
name = "outer"
bias_arcsec = 40
[sim.faults]
can_loss_percent = 5
fault_axis = "outer"
fault_on_move = 3
)",
                                       "t.toml");
  EXPECT_EQ(c.seed, 42u);
  EXPECT_DOUBLE_EQ(c.imu_rate_hz, 500.0);
  EXPECT_DOUBLE_EQ(c.delivery_ms, 1.0);  // a USB adapter's frame: the default
  EXPECT_DOUBLE_EQ(c.accelerometer.B.y(), -0.2);
  EXPECT_DOUBLE_EQ(c.accelerometer.M(2, 2), 0.03);
  // The short form splits each pair evenly between δ_jk and δ_kj.
  EXPECT_DOUBLE_EQ(c.accelerometer.M(0, 1), 0.001);
  EXPECT_DOUBLE_EQ(c.accelerometer.M(1, 0), 0.001);
  EXPECT_DOUBLE_EQ(c.accelerometer.M(2, 1), -0.003);
  EXPECT_DOUBLE_EQ(c.gyroscope.M(2, 0), 0.003);
  EXPECT_DOUBLE_EQ(c.gyroscope.M(0, 2), 0.0);
  EXPECT_DOUBLE_EQ(c.table.max_accel_dps2, 50.0);
  ASSERT_EQ(c.table.axes.size(), 1u);
  EXPECT_DOUBLE_EQ(find_axis_truth(c.table, "outer")->bias_arcsec, 40.0);
  EXPECT_EQ(find_axis_truth(c.table, "inner"), nullptr);
  EXPECT_DOUBLE_EQ(c.faults.can_loss_percent, 5.0);
  EXPECT_EQ(c.faults.fault_on_move, 3);
}

TEST(SimConfig, NoSimTableGivesAPerfectImu) {
  const SimConfig c = parse_sim_config("[site]\nlatitude_deg = 1\n", "t.toml");
  EXPECT_EQ(c.accelerometer.B, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.gyroscope.M, Eigen::Matrix3d::Zero());
}

TEST(SimConfig, PowerCycleAndBacklogKeys) {
  const SimConfig d = parse_sim_config("[sim]\n", "t.toml");
  EXPECT_DOUBLE_EQ(d.faults.power_off_s, 2.0);
  EXPECT_DOUBLE_EQ(d.faults.backlog_s, 0.0);
  const SimConfig c =
      parse_sim_config("[sim]\n[sim.faults]\npower_off_s = 0.5\nbacklog_s = 3\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.faults.power_off_s, 0.5);
  EXPECT_DOUBLE_EQ(c.faults.backlog_s, 3.0);
  EXPECT_EQ(error_of("[sim]\n[sim.faults]\nbacklog_s = 61\n"),
            "t.toml:3: sim.faults.backlog_s: must be in [0, 60], got 61");
}

TEST(SimConfig, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of("[sim]\n[sim.accelerometer]\nbiass = [1, 2, 3]\n"),
            "t.toml:3: sim.accelerometer.biass: unknown key");
  EXPECT_EQ(error_of("[sim]\nimu_rate_hz = 50\n"),
            "t.toml:2: sim.imu_rate_hz: must be in [100, 2000], got 50");
  EXPECT_EQ(error_of("[sim]\ndelivery_ms = 0.5\n"),
            "t.toml:2: sim.delivery_ms: must be in [1, 20], got 0.5");
  EXPECT_EQ(error_of("[sim]\n[sim.gyroscope]\nbias = [1, 2]\n"),
            "t.toml:3: sim.gyroscope.bias: expected an array of 3 numbers");
  EXPECT_EQ(error_of("[sim]\n[sim.faults]\ncan_loss_percent = \"lots\"\n"),
            "t.toml:3: sim.faults.can_loss_percent: expected a number");
  EXPECT_EQ(error_of("[sim]\n\n[[sim.table.axis]]\nbias_arcsec = 3\n"),
            "t.toml:3: sim.table.axis[0].name: required");
  EXPECT_EQ(error_of("[sim]\nseed = -1\n"), "t.toml:2: sim.seed: expected a non-negative integer");
  EXPECT_NE(error_of("[sim]\n[sim.accelerometer]\nmisalignment = [[0,0,0],[0,0,0],[0,0,0]]\n"
                     "scale_error = [0,0,0]\n")
                .find("sim.accelerometer.misalignment: give either"),
            std::string::npos);
  EXPECT_NE(error_of("[sim\n").find("t.toml:1: "), std::string::npos);  // TOML syntax
}

}  // namespace
}  // namespace calstand::sim
