#pragma once
// The shipped example stand (config/standd.example.toml) and the source tree's path, shared by
// the planning tests.

#include <string>

#include "config/load_config.hpp"

namespace calstand::planning_test {

inline const std::string kSrc = CALSTAND_SOURCE_DIR;

inline config::StandConfig example_stand() {
  return config::load_stand_config(kSrc + "/config/standd.example.toml");
}

}  // namespace calstand::planning_test
