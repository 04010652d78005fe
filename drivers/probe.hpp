#pragma once
// `standd --probe` (docs/api.md): the bring-up check of a new stand. Connects to the table and
// reads every axis once, starts the IMU and listens for listen_s seconds, and returns
//   {"table": {"axes": {"<name>": {"encoder_deg", "in_position", "fault"}}},
//    "imu": {"rate_hz", "frames", "errors", "sample": {"acc": [3], "gyro": [3]}}}
// with the last sample received. Nothing moves. An error (exit 1 for standd) names what failed:
// the table link, an axis read, the IMU start, or no sample within listen_s.
//
// Extra keys a lab finds useful ride along: per axis "status_raw" and "interlock_ok", for
// the table "transport"; for the IMU "transport", "samples", "lost", "listen_s", and in the
// sample "temperature" / "counter" where the IMU sends them.

#include <nlohmann/json.hpp>

#include "common/result.hpp"
#include "config/stand_config.hpp"

namespace calstand::drivers {

Result<nlohmann::json> probe_stand(const config::StandConfig& config, double listen_s);

}  // namespace calstand::drivers
