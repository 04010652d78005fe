#include "sim_stand/sim_core.hpp"

#include "calibration/reference.hpp"

namespace calstand::sim {

SimCore::SimCore(const config::StandConfig& stand, const SimConfig& sim,
                 std::vector<protocol::CanSignalSpec> signals)
    : sim_(sim),
      dt_s_(1.0 / sim.imu_rate_hz),
      table_(stand, sim),
      bank_(stand.table, table_),
      imu_(sim, calibration::site_gravity_mps2(stand.site),
           calibration::earth_rate_enu_radps(stand.site.latitude_deg)),
      stream_(stand.imu, sim, std::move(signals)) {}

ImuSample SimCore::advance() {
  ImuSample s = imu_.next(table_.true_dcm(), table_.table_rate_body_radps());
  table_.step(dt_s_);
  return s;
}

bool SimCore::stalled(double t) const {
  const Faults& f = sim_.faults;
  if (f.imu_stall_after_s <= 0 || t < f.imu_stall_after_s) return false;
  return f.imu_stall_for_s <= 0 || t < f.imu_stall_after_s + f.imu_stall_for_s;
}

}  // namespace calstand::sim
