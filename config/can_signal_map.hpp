#pragma once
// The CAN IMU's signal map, resolved in one place: the DBC file's signals first (a DBC signal
// maps to the quantity it is named after, case-insensitively; protocol/dbc.hpp), then every
// [[imu.signal]] of the config, which replaces a DBC signal of the same quantity.
// load_stand_config resolves it once and keeps it in ImuConfig::resolved_signals; the drivers
// and sim_stand take it from there.

#include <vector>

#include "config/stand_config.hpp"
#include "protocol/can_signal_spec.hpp"

namespace calstand::config {

// `dbc` with each of `overrides` replacing the signal of its quantity (appended in order).
std::vector<protocol::CanSignalSpec> merge_can_signals(
    std::vector<protocol::CanSignalSpec> dbc,
    const std::vector<protocol::CanSignalSpec>& overrides);

// imu.resolved_signals when load_stand_config has filled it; otherwise (a config from
// parse_stand_config alone) resolved now, reading imu.dbc if set. Throws LocatedError for an
// unreadable or malformed DBC file.
std::vector<protocol::CanSignalSpec> can_signal_map(const ImuConfig& imu);

}  // namespace calstand::config
