#pragma once
// The daemon's two clocks: CLOCK_MONOTONIC nanoseconds for everything timed (the IMU sources
// stamp samples on the same clock; common/monotonic_clock.hpp), and UTC wall time only for the
// records people read.

#include <string>

#include "common/monotonic_clock.hpp"

namespace calstand::daemon {

using calstand::monotonic_now_ns;
std::string utc_now_iso();  // "2026-12-12T10:23:45Z"

}  // namespace calstand::daemon
