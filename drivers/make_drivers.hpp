#pragma once
// The factories that turn the config into the real drivers (the daemon's fakes are chosen by
// tests, not here). Configuration problems — an unknown transport combination, a signal map
// without the six inertial quantities, an unreadable or malformed DBC file — throw (a
// LocatedError for the DBC, std::invalid_argument / std::runtime_error otherwise): they are
// startup errors, reported before anything moves.
//
// The CAN IMUs take their signal map from config::can_signal_map (config/can_signal_map.hpp):
// resolved once by load_stand_config, not re-read here.

#include <memory>

#include "config/stand_config.hpp"
#include "drivers/imu_source.hpp"
#include "drivers/table_driver.hpp"

namespace calstand::drivers {

std::unique_ptr<TableDriver> make_table_driver(const config::TableConfig& config);
std::unique_ptr<ImuSource> make_imu_source(const config::ImuConfig& config);

}  // namespace calstand::drivers
