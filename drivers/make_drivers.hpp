#pragma once
// The factories that turn the config into the real drivers (the daemon's fakes are chosen by
// tests, not here). Configuration problems — an unknown transport combination, a signal map
// without the six inertial quantities, an unreadable or malformed DBC file — throw (a
// LocatedError for the DBC, std::invalid_argument / std::runtime_error otherwise): they are
// startup errors, reported before anything moves.
//
// CAN signal map: the DBC file's signals first (names mapped to quantities by
// resolve_can_signals' rule: equal to a quantity name, case-insensitively), then every
// [[imu.signal]] of the config, which replaces a DBC signal of the same quantity.

#include <memory>
#include <vector>

#include "config/stand_config.hpp"
#include "drivers/imu_source.hpp"
#include "drivers/table_driver.hpp"
#include "protocol/can_signal_spec.hpp"

namespace calstand::drivers {

std::unique_ptr<TableDriver> make_table_driver(const config::TableConfig& config);
std::unique_ptr<ImuSource> make_imu_source(const config::ImuConfig& config);

// The merged CAN signal map (reads config.dbc if set).
std::vector<protocol::CanSignalSpec> resolve_can_signals(const config::ImuConfig& config);

}  // namespace calstand::drivers
