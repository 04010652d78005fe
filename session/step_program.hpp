#pragma once
// StepProgram: a plan resolved against this stand, what the session engine executes.
// Axis names are turned into indices in config order (outermost first) once, when the
// session is created, so the table thread never looks a name up and never meets an unknown
// axis. A static step's axis without an angle stays where the previous step left it.
// Limits and [stop_early] targets are the plan's own structs (planning/plan.hpp), SI.
// Travel (planning/travel_plan.hpp) fills target_deg: the absolute angle, in the table's
// continuous frame, each axis moves to before the step (k·360° equivalents chosen so that the
// plan stays within the soft limits), and the envelope the step may sweep.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planning/plan.hpp"

namespace calstand::daemon {

struct ProgramStep {
  enum class Kind { static_step, rate_step, prompt_step };
  Kind kind = Kind::static_step;
  std::vector<std::optional<double>> angles_deg;  // per config axis
  int rate_axis = -1;                             // rate steps
  double rate_dps = 0.0;
  double revolutions = 0.0;
  std::string prompt;     // prompt steps
  double settle_s = 2.0;  // the plan's value or the step's override
  double dwell_s = 10.0;  // static and prompt steps; with dwell_target the longest dwell
  // Adaptive dwell (plan.hpp): the step ends once its mean's 1σ reaches these targets.
  std::optional<plans::DwellTarget> dwell_target;
  Eigen::Vector3d mount_ek_deg =
      Eigen::Vector3d::Zero();  // IMU mount in force (prompts may change it)
  bool allan_record = false;  // record = "allan": samples kept, left out of solve and live estimate
  int line = 0;               // where the step starts in plan.toml, for messages
  // Travel planning's choice: per axis the move before the step (nullopt: the axis stays),
  // and the lowest/highest angle the step may take it to.
  std::vector<std::optional<double>> target_deg;
  std::vector<double> low_deg, high_deg;
};

// One parameter group of a triad's limits: its name in result.json, its range in the parameter
// vector (triad_estimate.hpp's order) and the value, when the plan sets one.
struct LimitGroup {
  std::string_view name;
  int first, end;
  std::optional<double> value;
};

// In name order, the order result.json and record.json have always listed the parameters in.
inline std::array<LimitGroup, 3> limit_groups(const plans::TriadLimits& l) {
  return {{{"bias", 0, 3, l.bias},
           {"nonorthogonality", 6, 9, l.nonorthogonality},
           {"scale_error", 3, 6, l.scale_error}}};
}

struct StepProgram {
  std::string name;
  std::string source_name;  // plan.toml's path, for located messages
  std::vector<ProgramStep> steps;
  plans::PlanLimits limits;  // absolute limits per triad
  bool calibrate_accelerometer = true;
  bool calibrate_gyroscope = true;
  // [stop_early]: 1σ targets of the live accelerometer and gyroscope estimates. None set:
  // every step runs; otherwise session/stop_rule.hpp decides which steps are skipped.
  std::optional<plans::TriadLimits> stop_early;
  std::optional<plans::TriadLimits> stop_early_gyroscope;
};

}  // namespace calstand::daemon
