#include "sim_stand/axis_model.hpp"

#include <algorithm>
#include <cmath>

#include "sim_stand/random_streams.hpp"

namespace calstand::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Quick-stop deceleration of a faulted drive, in multiples of max_accel_dps2.
constexpr double kQuickStopFactor = 4.0;

double approach(double v, double target, double max_step) {
  if (v < target) return std::min(target, v + max_step);
  return std::max(target, v - max_step);
}

double wrap_to(double deg, double modulo) {
  double w = std::fmod(deg, modulo);
  if (w < 0) w += modulo;
  return w >= modulo ? 0.0 : w;
}

double nearest_equivalent(double deg, double near, double modulo) {
  return deg + modulo * std::round((near - deg) / modulo);
}

}  // namespace

AxisModel::AxisModel(AxisParams params, uint64_t seed, int axis_index)
    : p_(std::move(params)),
      move_rng_(make_stream(seed, StreamId::axis_move_error, static_cast<uint64_t>(axis_index))),
      encoder_rng_(
          make_stream(seed, StreamId::axis_encoder_noise, static_cast<uint64_t>(axis_index))) {
  // Powered up holding commanded 0: the true angle is off by the bias alone.
  pos_deg_ = goal_deg_ = p_.bias_deg;
}

// What the target register means: an absolute angle, or (single-turn drive) an angle within
// one turn that the drive places: nearest to where it is on a continuous axis, within its
// travel on a limited one. A continuous axis with an absolute target also turns the short way.
double AxisModel::resolve_target(double target_deg) const {
  const double m = p_.encoder_modulo_deg > 0 ? p_.encoder_modulo_deg : 360.0;
  if (continuous()) return nearest_equivalent(target_deg, pos_deg_, m);
  if (p_.encoder_modulo_deg > 0)
    return nearest_equivalent(target_deg, 0.5 * (p_.min_deg + p_.max_deg), m);
  return target_deg;
}

bool AxisModel::command_move(double register_deg) {
  if (fault_) return false;
  const double target_deg = resolve_target(register_deg);
  // A target at a limit arrives through a scaled register (180° as 18000000 · 1e-5 is
  // 180.00000000000003): limits are checked with a slack far below any register's LSB.
  constexpr double kLimitSlackDeg = 1e-9;
  if (!continuous() &&
      !(target_deg >= p_.min_deg - kLimitSlackDeg && target_deg <= p_.max_deg + kLimitSlackDeg)) {
    raise_fault();
    return false;
  }
  ++moves_;
  commanded_deg_ = target_deg;
  double goal = target_deg + p_.bias_deg + p_.random_deg * standard_normal(move_rng_);
  if (p_.never_in_position) {
    // Stops short: far enough outside the tolerance that no rounding hides it.
    const double dir = goal >= pos_deg_ ? 1.0 : -1.0;
    goal -= dir * std::max(0.05, 50.0 * p_.position_tolerance_deg);
  }
  move_start_deg_ = pos_deg_;
  goal_deg_ = goal;
  fault_pending_ = p_.fault_on_move > 0 && moves_ == p_.fault_on_move;
  ring_amp_deg_ = 0.0;
  mode_ = Mode::move;
  return true;
}

bool AxisModel::command_rate(double rate_dps) {
  if (fault_) return false;
  if (!(std::abs(rate_dps) <= p_.max_rate_dps + 1e-9)) {
    raise_fault();
    return false;
  }
  rate_cmd_dps_ = rate_dps;
  ring_amp_deg_ = 0.0;
  mode_ = Mode::rate;
  return true;
}

void AxisModel::command_stop() {
  if (!p_.fault_needs_reset) fault_ = watchdog_ = false;
  fault_pending_ = false;
  if (mode_ != Mode::hold) mode_ = Mode::braking;
}

void AxisModel::command_reset() { fault_ = watchdog_ = false; }

void AxisModel::raise_fault(bool watchdog) {
  fault_ = true;
  watchdog_ = watchdog_ || watchdog;
  fault_pending_ = false;
  if (mode_ != Mode::hold) mode_ = Mode::braking;
}

void AxisModel::power_cycle() {
  fault_ = watchdog_ = fault_pending_ = false;
  vel_dps_ = 0.0;
  ring_amp_deg_ = 0.0;
  goal_deg_ = pos_deg_;
  mode_ = Mode::hold;
}

void AxisModel::step(double dt_s) {
  const double a = p_.max_accel_dps2;
  switch (mode_) {
    case Mode::hold:
      ring_t_s_ += dt_s;
      break;
    case Mode::move: {
      const double e = goal_deg_ - pos_deg_;
      // The fastest speed v from which the axis, after this step, can still brake to the
      // goal: v² = 2a(|e| − v·dt), the discrete form of v = √(2a|e|) (which would lag and
      // creep at the end); never more than the distance left in one step.
      const double ad = a * dt_s;
      const double v_brake = -ad + std::sqrt(ad * ad + 2.0 * a * std::abs(e));
      const double v_des =
          std::copysign(std::min({p_.max_rate_dps, v_brake, std::abs(e) / dt_s}), e);
      vel_dps_ = approach(vel_dps_, v_des, a * dt_s);
      pos_deg_ += vel_dps_ * dt_s;
      if (fault_pending_ &&
          std::abs(pos_deg_ - move_start_deg_) >= 0.5 * std::abs(goal_deg_ - move_start_deg_)) {
        raise_fault();
        break;
      }
      if (std::abs(goal_deg_ - pos_deg_) < 1e-9 && std::abs(vel_dps_) <= a * dt_s) {
        const double dir = goal_deg_ >= move_start_deg_ ? 1.0 : -1.0;
        pos_deg_ = goal_deg_;
        vel_dps_ = 0.0;
        ring_amp_deg_ = dir * p_.settle_overshoot_deg;
        ring_t_s_ = 0.0;
        mode_ = Mode::hold;
      }
      break;
    }
    case Mode::rate:
      vel_dps_ = approach(vel_dps_, rate_cmd_dps_, a * dt_s);
      pos_deg_ += vel_dps_ * dt_s;
      break;
    case Mode::braking:
      // A faulted drive brakes with its quick-stop ramp, a stop command with the normal one.
      vel_dps_ = approach(vel_dps_, 0.0, (fault_ ? kQuickStopFactor : 1.0) * a * dt_s);
      pos_deg_ += vel_dps_ * dt_s;
      if (vel_dps_ == 0.0) {
        goal_deg_ = pos_deg_;
        ring_amp_deg_ = 0.0;
        mode_ = Mode::hold;
      }
      break;
  }
  // The limit switches of a limited axis.
  if (!continuous() && !fault_ &&
      (pos_deg_ < p_.min_deg - p_.limit_switch_deg || pos_deg_ > p_.max_deg + p_.limit_switch_deg))
    raise_fault();
}

double AxisModel::ring_envelope_deg() const {
  if (mode_ != Mode::hold || ring_amp_deg_ == 0.0) return 0.0;
  return std::abs(ring_amp_deg_) * std::exp(-ring_t_s_ / p_.settle_tau_s);
}

double AxisModel::true_angle_deg() const {
  if (mode_ != Mode::hold || ring_amp_deg_ == 0.0) return pos_deg_;
  const double w = 2 * kPi * p_.settle_freq_hz;
  return pos_deg_ +
         ring_amp_deg_ * std::exp(-ring_t_s_ / p_.settle_tau_s) * std::cos(w * ring_t_s_);
}

double AxisModel::true_rate_dps() const {
  if (mode_ != Mode::hold || ring_amp_deg_ == 0.0) return vel_dps_;
  const double w = 2 * kPi * p_.settle_freq_hz;
  const double env = ring_amp_deg_ * std::exp(-ring_t_s_ / p_.settle_tau_s);
  return env * (-std::cos(w * ring_t_s_) / p_.settle_tau_s - w * std::sin(w * ring_t_s_));
}

double AxisModel::encoder_deg() {
  const double noise = p_.encoder_noise_deg * standard_normal(encoder_rng_);
  const double angle = true_angle_deg() + noise;
  return p_.encoder_modulo_deg > 0 ? wrap_to(angle, p_.encoder_modulo_deg) : angle;
}

bool AxisModel::in_position() const {
  if (fault_ || (p_.never_in_position && mode_ != Mode::rate)) return false;
  switch (mode_) {
    case Mode::hold:
      return ring_envelope_deg() <= p_.position_tolerance_deg;
    case Mode::rate:
      return std::abs(vel_dps_ - rate_cmd_dps_) <= p_.rate_tolerance_dps;
    default:
      return false;
  }
}

}  // namespace calstand::sim
