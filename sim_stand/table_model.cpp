#include "sim_stand/table_model.hpp"

#include <algorithm>

#include "calibration/attitude.hpp"
#include "config/make_stand_chain.hpp"

namespace calstand::sim {
namespace {

std::vector<AxisModel> make_axes(const config::StandConfig& stand, const SimConfig& sim) {
  std::vector<AxisModel> axes;
  const TableTruth& t = sim.table;
  for (size_t i = 0; i < stand.table.axes.size(); ++i) {
    const config::TableAxis& a = stand.table.axes[i];
    AxisParams p;
    p.name = a.name;
    p.min_deg = a.min_deg;
    p.max_deg = a.max_deg;
    p.max_rate_dps = a.max_rate_dps > 0 ? a.max_rate_dps : 10.0;
    p.max_accel_dps2 = t.max_accel_dps2;
    p.position_tolerance_deg = t.position_tolerance_deg;
    p.rate_tolerance_dps = t.rate_tolerance_dps;
    p.settle_overshoot_deg = t.settle_overshoot_deg;
    p.settle_tau_s = t.settle_tau_s;
    p.settle_freq_hz = t.settle_freq_hz;
    if (const AxisTruth* truth = find_axis_truth(t, a.name)) {
      p.bias_deg = truth->bias_arcsec / 3600.0;
      p.random_deg = truth->random_arcsec / 3600.0;
      p.encoder_noise_deg = truth->encoder_noise_arcsec / 3600.0;
    }
    p.continuous = a.continuous;
    p.encoder_modulo_deg = a.encoder_modulo_deg.value_or(0.0);
    p.fault_needs_reset = a.command.reset.has_value();
    p.limit_switch_deg = 0.1 + t.settle_overshoot_deg;
    if (sim.faults.fault_axis == a.name) p.fault_on_move = sim.faults.fault_on_move;
    p.never_in_position = sim.faults.never_in_position_axis == a.name;
    axes.emplace_back(p, sim.seed, static_cast<int>(i));
  }
  return axes;
}

}  // namespace

TableModel::TableModel(const config::StandConfig& stand, const SimConfig& sim)
    : chain_(config::make_stand_chain(stand)), axes_(make_axes(stand, sim)) {
  for (const AxisModel& a : axes_) extremes_.emplace_back(a.true_angle_deg(), a.true_angle_deg());
  if (stand.table.heartbeat) {
    heartbeat_timeout_s_ =
        sim.table.heartbeat_missed_periods * stand.table.heartbeat->period_ms / 1000.0;
  }
}

void TableModel::step(double dt_s) {
  t_s_ += dt_s;
  if (heartbeat_timeout_s_ && heartbeat_armed_ && !heartbeat_tripped_ &&
      t_s_ - last_change_s_ > *heartbeat_timeout_s_) {
    heartbeat_tripped_ = true;
    for (AxisModel& a : axes_) a.raise_fault(true);
  }
  for (size_t i = 0; i < axes_.size(); ++i) {
    axes_[i].step(dt_s);
    const double angle = axes_[i].true_angle_deg();
    extremes_[i].first = std::min(extremes_[i].first, angle);
    extremes_[i].second = std::max(extremes_[i].second, angle);
  }
}

void TableModel::power_cycle() {
  for (AxisModel& a : axes_) a.power_cycle();
  heartbeat_armed_ = heartbeat_tripped_ = false;
  last_heartbeat_.reset();
}

void TableModel::heartbeat(uint16_t value) {
  if (last_heartbeat_ && *last_heartbeat_ != value) {
    heartbeat_armed_ = true;
    heartbeat_tripped_ = false;
    last_change_s_ = t_s_;
  }
  last_heartbeat_ = value;
}

std::vector<double> TableModel::true_angles_deg() const {
  std::vector<double> out;
  for (const AxisModel& a : axes_) out.push_back(a.true_angle_deg());
  return out;
}

std::vector<double> TableModel::commanded_angles_deg() const {
  std::vector<double> out;
  for (const AxisModel& a : axes_) out.push_back(a.commanded_deg());
  return out;
}

Eigen::Matrix3d TableModel::true_dcm() const { return chain_.dcm(true_angles_deg()); }

Eigen::Vector3d TableModel::table_rate_body_radps() const {
  const std::vector<double> angles = true_angles_deg();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int i = 0; i < axis_count(); ++i) {
    const double rate = axes_[i].true_rate_dps();
    if (rate != 0.0) w += rate * calibration::kDegToRad * chain_.spin_axis_body(angles, i);
  }
  return w;
}

}  // namespace calstand::sim
