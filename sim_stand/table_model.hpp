#pragma once
// The simulated table: its axes (outermost first, as in [[table.axis]]), the stand kinematics
// that turn the *true* axis angles into the IMU's true attitude, and the drive's communication
// watchdog on the heartbeat register.
//
// Table angular rate in body axes: ω_table = Σ_i θ̇_i · spin_axis_body(θ, i) (rad/s), the rate
// of each carriage about its own axis carried to the body frame (calibration/stand_chain.hpp).
// Heartbeat watch: armed by the first change of the heartbeat counter; when it then stays
// unchanged for heartbeat_missed_periods · period_ms of simulated time every axis brakes and
// raises its fault bit (and its watchdog bit, where the status has one). A later change of the
// counter re-arms it; the fault itself stays latched until the reset command (or, on a drive
// without a reset code, a stop command), like the drive's.
// power_cycle(): every axis comes up holding where it is, without a fault; the watch is
// unarmed. The lowest and highest true angle of each axis are kept (extremes_deg).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"
#include "sim_stand/axis_model.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

class TableModel {
 public:
  TableModel(const config::StandConfig& stand, const SimConfig& sim);

  int axis_count() const { return static_cast<int>(axes_.size()); }
  AxisModel& axis(int i) { return axes_.at(i); }
  const AxisModel& axis(int i) const { return axes_.at(i); }
  int axis_index(const std::string& name) const { return chain_.axis_index(name); }

  void step(double dt_s);
  double time_s() const { return t_s_; }

  std::vector<double> true_angles_deg() const;
  std::vector<double> commanded_angles_deg() const;
  Eigen::Matrix3d true_dcm() const;  // ENU → body
  Eigen::Vector3d table_rate_body_radps() const;
  const calibration::StandChain& chain() const { return chain_; }

  // A heartbeat register write with its value.
  void heartbeat(uint16_t value);
  bool heartbeat_tripped() const { return heartbeat_tripped_; }
  void power_cycle();
  const std::vector<std::pair<double, double>>& extremes_deg() const { return extremes_; }

 private:
  calibration::StandChain chain_;
  std::vector<AxisModel> axes_;
  double t_s_ = 0.0;
  std::optional<double> heartbeat_timeout_s_;
  std::optional<uint16_t> last_heartbeat_;
  double last_change_s_ = 0.0;
  bool heartbeat_armed_ = false;
  bool heartbeat_tripped_ = false;
  std::vector<std::pair<double, double>> extremes_;
};

}  // namespace calstand::sim
