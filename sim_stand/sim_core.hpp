#pragma once
// The simulator without its I/O: table, register map, IMU model and stream encoder, advanced
// one IMU sample at a time. The event loop (simulator.cpp) drives it from the clock and the
// sockets; tests drive it by hand, with commands at chosen sample indices.
//
// One sample: the IMU sample is taken from the table's current true state (attitude and
// rate), then the table is stepped by dt = 1 / imu_rate_hz. Sample k therefore belongs to
// simulated time t_k = k · dt.

#include <vector>

#include "config/stand_config.hpp"
#include "protocol/can_signal_spec.hpp"
#include "sim_stand/imu_model.hpp"
#include "sim_stand/imu_stream.hpp"
#include "sim_stand/register_bank.hpp"
#include "sim_stand/sim_config.hpp"
#include "sim_stand/table_model.hpp"

namespace calstand::sim {

class SimCore {
 public:
  // signals: the CAN signal map (config::can_signal_map), empty for a serial IMU.
  SimCore(const config::StandConfig& stand, const SimConfig& sim,
          std::vector<protocol::CanSignalSpec> signals);
  SimCore(const SimCore&) = delete;
  SimCore& operator=(const SimCore&) = delete;

  ImuSample advance();
  double time_of(const ImuSample& s) const { return static_cast<double>(s.index) * dt_s_; }
  // The imu_stall fault: is a sample at simulated time t withheld?
  bool stalled(double t) const;

  TableModel& table() { return table_; }
  const TableModel& table() const { return table_; }
  RegisterBank& bank() { return bank_; }
  ImuStream& stream() { return stream_; }
  const ImuStream& stream() const { return stream_; }
  const ImuModel& imu() const { return imu_; }

 private:
  const SimConfig& sim_;
  double dt_s_;
  TableModel table_;
  RegisterBank bank_;
  ImuModel imu_;
  ImuStream stream_;
};

}  // namespace calstand::sim
