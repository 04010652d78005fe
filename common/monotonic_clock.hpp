#pragma once
// CLOCK_MONOTONIC in nanoseconds: the one clock of every sample timestamp, every deadline and
// every "seconds since" in standd, the drivers and sim_stand. It never steps with NTP or a
// date change, so a timeout measured on it is as long as it says.

#include <cstdint>

namespace calstand {

int64_t monotonic_now_ns();

}  // namespace calstand
