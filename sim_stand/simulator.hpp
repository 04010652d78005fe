#pragma once
// sim_stand's event loop: one thread, one poll() over the signalfd (SIGINT, SIGTERM), a
// periodic timerfd, the Modbus descriptors and the IMU pty.
//
// Time: simulated time advances in IMU samples, t_k = k / imu_rate_hz. On each timer tick the
// loop generates every sample due by the monotonic clock since start (so the pace is real
// time and a late tick catches up, never skips); for each sample the table's true state gives
// the attitude and rate, the IMU model the sample, the stream encoder its bytes. Modbus
// requests are served between ticks against the state at the current sample. Nothing in a
// sample's content depends on the wall clock: the stream is a pure function of the seed, the
// sample index and the table's trajectory (which the client's commands decide).
// Output: bytes queue up to kMaxQueuedBytes for a reader that is slower than the stream (or
// absent); beyond that whole samples are dropped and counted, as a UART would lose them.

#include <cstdint>
#include <optional>
#include <string>

#include "config/stand_config.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

struct RunOptions {
  std::optional<int> port;  // overrides [table] port; 0 = any free port
  bool links = true;        // symlink the configured device paths to the ptys
  double duration_s = 0.0;  // exit after this long (0 = until SIGTERM/SIGINT)
};

// Runs until SIGINT/SIGTERM (or duration). Prints the ready line on stdout. Returns the exit
// code: 0 after a clean stop, 1 when an endpoint cannot be set up (message on stderr).
int run_simulator(const config::StandConfig& stand, const SimConfig& sim, const RunOptions& opt);

}  // namespace calstand::sim
