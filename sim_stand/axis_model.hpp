#pragma once
// One simulated table axis: a drive that moves with rate and acceleration limits, rings and
// settles, and is not quite where it was told to go.
//
// Motion (simulated time, stepped by the caller with a fixed dt):
//   move:  the profile position p follows a trapezoid (accelerate at a, cruise at v_max,
//          decelerate at a) to the *true* goal = commanded + bias + random, where random is one
//          N(0, random_arcsec²) draw per move. Once p reaches the goal the axis rings:
//          true angle = goal + A·e^(−t/τ)·cos(2πf t), A = settle_overshoot_deg in the
//          direction of travel. in_position reads 1 once A·e^(−t/τ) ≤ position_tolerance_deg.
//   rate:  v ramps at a to the commanded rate; in_position once |v − v_cmd| ≤ rate_tolerance.
//   stop:  v ramps to 0 at a; the axis then holds where it stopped (in_position 1).
// The encoder reads the true angle plus N(0, encoder_noise_arcsec²) per read, modulo
// encoder_modulo_deg when the register counts one turn (0 ≤ reading < modulo). A continuous
// axis (slip rings, `continuous = true`) has no limits and moves to the equivalent of a target
// nearest to where it is; with a single-turn encoder the target register counts one turn too,
// and a limited axis takes it as the equivalent within its travel.
// Limited travel: a target outside [min_deg, max_deg] is refused with a fault, and an axis
// that passes a limit by more than limit_switch_deg (its limit switch) faults.
// A fault (raised by the heartbeat watch, a limit, or the configured fault injection) brakes
// the axis with the drive's quick-stop ramp (4 × max_accel_dps2) and latches the fault bit:
// until command_reset() on a drive with a reset code (fault_needs_reset), else until the next
// stop command. A fault raised by the heartbeat watch also sets watchdog().
// Angles in degrees, rates in deg/s, time in seconds.

#include <cstdint>
#include <random>
#include <string>

#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

struct AxisParams {
  std::string name;
  double min_deg = -180.0, max_deg = 180.0;
  double max_rate_dps = 10.0;
  double max_accel_dps2 = 90.0;
  double position_tolerance_deg = 0.001;
  double rate_tolerance_dps = 0.01;
  double settle_overshoot_deg = 0.01;
  double settle_tau_s = 0.15;
  double settle_freq_hz = 3.0;
  double bias_deg = 0.0;
  double random_deg = 0.0;
  double encoder_noise_deg = 0.0;
  bool continuous = false;          // slip rings: no limits
  double encoder_modulo_deg = 0.0;  // > 0: a single-turn encoder (and target)
  double limit_switch_deg = 0.1;    // how far past a soft limit the drive faults
  bool fault_needs_reset = false;   // only command_reset() clears a latched fault
  int fault_on_move = 0;            // 0: never; n: fault bit half-way through the n-th move
  bool never_in_position = false;   // stops short of the goal and never reports in position
};

class AxisModel {
 public:
  enum class Mode { hold, move, rate, braking };

  AxisModel(AxisParams params, uint64_t seed, int axis_index);

  // Commands as the drive receives them. Each returns false (and does nothing) when the
  // drive refuses it: faulted, target outside the limits, rate above max_rate_dps.
  bool command_move(double register_deg);
  bool command_rate(double rate_dps);
  void command_stop();   // clears a latched fault unless fault_needs_reset
  void command_reset();  // clears a latched fault
  void raise_fault(bool watchdog = false);
  // Power lost and back: the drive comes up holding where it is, without a fault.
  void power_cycle();

  void step(double dt_s);

  double true_angle_deg() const;
  double true_rate_dps() const;  // including the settle ring's rate
  double commanded_deg() const { return commanded_deg_; }
  double goal_deg() const { return goal_deg_; }  // true goal of the current move
  double encoder_deg();                          // draws the encoder noise
  bool in_position() const;
  bool fault() const { return fault_; }
  bool watchdog() const { return watchdog_; }
  Mode mode() const { return mode_; }
  int moves() const { return moves_; }
  const AxisParams& params() const { return p_; }

 private:
  bool continuous() const { return p_.continuous; }
  double ring_envelope_deg() const;
  double resolve_target(double target_deg) const;

  AxisParams p_;
  std::mt19937_64 move_rng_;
  std::mt19937_64 encoder_rng_;
  Mode mode_ = Mode::hold;
  double pos_deg_ = 0.0;  // profile position (without the ring)
  double vel_dps_ = 0.0;
  double goal_deg_ = 0.0;
  double commanded_deg_ = 0.0;
  double rate_cmd_dps_ = 0.0;
  double ring_amp_deg_ = 0.0;  // signed amplitude of the ring after the last move
  double ring_t_s_ = 0.0;
  bool fault_ = false;
  bool watchdog_ = false;
  bool fault_pending_ = false;  // this move faults half-way
  double move_start_deg_ = 0.0;
  int moves_ = 0;
};

}  // namespace calstand::sim
