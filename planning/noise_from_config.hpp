#pragma once
// plan-check's noise densities for a stand: [imu.noise] of standd.toml when given, else the
// MEMS defaults of NoiseDensities (docs/plans.md). For standd's 422 check and standcal.

#include "config/stand_config.hpp"
#include "planning/plan_observability.hpp"

namespace calstand::plans {

inline NoiseDensities noise_densities(const config::StandConfig& stand) {
  NoiseDensities n;
  if (stand.imu.noise) {
    n.acc_mps2_per_rthz = stand.imu.noise->acc_density_mps2_per_rthz;
    n.gyro_radps_per_rthz = stand.imu.noise->gyro_density_radps_per_rthz;
  }
  return n;
}

}  // namespace calstand::plans
