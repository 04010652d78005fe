#pragma once
// Reading standd.toml (docs/configuration.md) into a StandConfig, for standd, standcal and
// sim_stand.
//
// Every problem is a calstand::LocatedError "FILE:LINE: key: what is wrong". Unknown keys are
// errors (typo protection) except the whole [sim] table, which sim_stand parses itself from
// the same text (sim_stand/sim_config.hpp). Defaults and every key: docs/configuration.md.
// Devices ("/dev/ttyUSB0" or "usb:VID:PID[:SERIAL]") are kept as strings; drivers/ resolves
// them. imu.dbc is stored as a path; load_stand_config reads that file once and keeps the
// merged CAN signal map in imu.resolved_signals (config/can_signal_map.hpp).

#include <string>
#include <string_view>

#include "config/stand_config.hpp"

namespace calstand::config {

StandConfig parse_stand_config(std::string_view toml_text, const std::string& source_name);

// Reads the file and parses it; an unreadable file is a LocatedError with line 0.
StandConfig load_stand_config(const std::string& path);

// The same for the file's text, read by the caller: standd reads standd.toml once and hashes
// exactly the bytes it parsed (a second read could see another file, and a pipe cannot be
// read twice). `path` names the source and anchors a relative imu.dbc.
StandConfig load_stand_config_text(std::string_view text, const std::string& path);

}  // namespace calstand::config
