#pragma once
// The shipped simulator configuration (config/sim.toml), shared by the sim_stand tests.

#include <string>

namespace calstand::sim::testing {

inline const std::string kSimToml = std::string(CALSTAND_SOURCE_DIR) + "/config/sim.toml";

}  // namespace calstand::sim::testing
