#pragma once
// The bridge from standd.toml to the pure kinematics: [stand] base/mount and the
// [[table.axis]] vectors (outermost first) as a calibration::StandChain.

#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"

namespace calstand::config {

calibration::StandChain make_stand_chain(const StandConfig& config);

}  // namespace calstand::config
