#pragma once
// A calibration plan (docs/plans.md): the sequence of stand attitudes and rate steps of a session,
// with settle and dwell times and optional acceptance limits. Parsed from TOML text only (no
// file I/O here: config/load_plan_file.hpp reads files).
//
// Step kinds:
//   static — move every axis to angles_deg, settle settle_s, average dwell_s of samples;
//   rate   — set the axes of angles_deg, then turn axis `rate_axis` at rate_dps (deg/s, sign =
//            direction, right-handed about the axis vector) for `revolutions` whole turns after
//            settling; the spinning axis may be left out of angles_deg (its start angle is
//            irrelevant to the mean rate);
//   prompt — move to angles_deg if any are given, wait for an operator's confirm, then settle
//            and average dwell_s like a static step. Its attitude comes from the measurement;
//            `mount` (Euler–Krylov degrees) optionally states the IMU mount the operator was asked
//            to make, which then holds for this and every later step (plan-check uses it).
//   A static step with `record = "allan"` is a noise recording: a (long) dwell whose raw samples
//   are kept as samples/NNN.npy for `standcal allan`, left out of the calibration solve and of
//   the live estimate (docs/noise-and-ekf.md).
// [stop_early] accelerometer = {…}, gyroscope = {…} (bias, scale_error, nonorthogonality): 1σ
//   targets (SI) of the live estimates (the accelerometer's Kalman filter, the gyroscope's
//   re-solve after each rate step). Order-aware (docs/plans.md, session/stop_rule.hpp): a step
//   is skipped only once every triad it informs has met its targets — static and prompt steps
//   the accelerometer, rate steps the gyroscope — so no triad is starved; a calibrated triad
//   without targets has every one of its steps run.
// dwell_target = {acc_mps2, gyro_radps, min_s}: adaptive dwell of static and prompt steps; a
//   step ends once the 1σ of its mean (sample scatter sd/√n, or the [imu.noise] density's N/√T
//   when that is larger) is at most the target on every axis, after at least min_s and
//   kMinDwellSamples samples, and at the latest after its dwell_s.
// Times are seconds, angles degrees, rates deg/s. Limits are absolute, SI (m/s², rad/s, 1).

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calstand::plans {

enum class StepKind { static_step, rate_step, prompt };

struct PlanStep {
  StepKind kind = StepKind::static_step;
  std::map<std::string, double> angles_deg;  // axis name → angle
  std::string rate_axis;                     // rate steps
  double rate_dps = 0.0;
  int revolutions = 0;
  std::string prompt;                           // prompt steps
  std::optional<Eigen::Vector3d> mount_ek_deg;  // prompt steps: the new nominal mount
  std::optional<double> settle_s, dwell_s;      // overrides of the plan's values
  bool allan_record = false;                    // record = "allan" (static steps only)
  int line = 0;                                 // where the step starts in the source
};

struct TriadLimits {
  std::optional<double> bias;              // m/s² or rad/s, each axis
  std::optional<double> scale_error;       // dimensionless
  std::optional<double> nonorthogonality;  // dimensionless, each pair
};

struct PlanLimits {
  std::optional<TriadLimits> accelerometer;
  std::optional<TriadLimits> gyroscope;
};

// Adaptive dwell (dwell_target): 1σ targets of a static step's mean, per axis.
struct DwellTarget {
  std::optional<double> acc_mps2;    // m/s²
  std::optional<double> gyro_radps;  // rad/s
  double min_s = 1.0;                // the scatter is not trusted before this much dwell
};

// Below this many samples a dwell's scatter is not trusted whatever min_s says: the sd of n
// samples is itself off by ~1/√(2n) (5 % at 200), and a stop on the first crossing of a noisy
// sd/√n favours the samples that happened to scatter little.
inline constexpr int kMinDwellSamples = 200;

struct Plan {
  std::string source_name;       // for messages
  std::size_t source_bytes = 0;  // size of the text it was parsed from (plan_limits.hpp)
  std::string name;
  std::string description;
  double settle_s = 2.0;
  double dwell_s = 10.0;
  int settle_line = 0, dwell_line = 0;  // where they are set in the source (0: defaults)
  bool calibrate_accelerometer = true;  // calibrate = ["accelerometer", "gyroscope"]
  bool calibrate_gyroscope = true;
  PlanLimits limits;
  std::optional<TriadLimits> stop_early;  // [stop_early] accelerometer = {…}: 1σ targets
  // [stop_early] gyroscope = {…}: 1σ targets of the live gyroscope re-solve. A field of its own
  // beside the accelerometer's (not a struct of both) so that code reading stop_early keeps
  // its meaning.
  std::optional<TriadLimits> stop_early_gyroscope;
  std::optional<DwellTarget> dwell_target;  // adaptive dwell; nullopt: every dwell is dwell_s
  std::vector<PlanStep> steps;

  double settle_for(const PlanStep& s) const { return s.settle_s.value_or(settle_s); }
  double dwell_for(const PlanStep& s) const { return s.dwell_s.value_or(dwell_s); }
  bool has_stop_early() const { return stop_early || stop_early_gyroscope; }
  // The adaptive dwell of a step: static and prompt steps that are not noise recordings (a
  // recording is asked for its length; a rate step lasts whole revolutions).
  std::optional<DwellTarget> dwell_target_for(const PlanStep& s) const {
    if (s.kind == StepKind::rate_step || s.allan_record) return std::nullopt;
    return dwell_target;
  }
};

// Throws calstand::LocatedError "SOURCE:LINE: key: what" on any problem, unknown keys
// included. A plan needs a name and at least one step.
Plan parse_plan(std::string_view toml_text, const std::string& source_name);

// Seconds a step takes at the table (settle + dwell, or settle + revolutions at the rate),
// not counting the move or an operator. With dwell_target this is the longest it may take.
double step_duration_s(const Plan& plan, const PlanStep& step);

}  // namespace calstand::plans
