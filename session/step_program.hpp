#pragma once
// StepProgram: a plan resolved against this stand, what the session engine executes.
// Axis names are turned into indices in config order (outermost first) once, when the
// session is created, so the table thread never looks a name up and never meets an unknown
// axis. A static step's axis without an angle stays where the previous step left it.
// Limits are kept as in the plan: triad → parameter group → absolute limit (SI).
// Travel (planning/travel_plan.hpp) fills target_deg: the absolute angle, in the table's
// continuous frame, each axis moves to before the step (k·360° equivalents chosen so that the
// plan stays within the soft limits), and the envelope the step may sweep.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace calstand::daemon {

struct ProgramStep {
  enum class Kind { static_step, rate_step, prompt_step };
  Kind kind = Kind::static_step;
  std::vector<std::optional<double>> angles_deg;  // per config axis
  int rate_axis = -1;                             // rate steps
  double rate_dps = 0.0;
  double revolutions = 0.0;
  std::string prompt;                             // prompt steps
  double settle_s = 2.0;                          // the plan's value or the step's override
  double dwell_s = 10.0;                          // static and prompt steps
  Eigen::Vector3d mount_ek_deg = Eigen::Vector3d::Zero();  // IMU mount in force (prompts may change it)
  bool allan_record = false;  // record = "allan": samples kept, left out of solve and live estimate
  int line = 0;               // where the step starts in plan.toml, for messages
  // Travel planning's choice: per axis the move before the step (nullopt: the axis stays),
  // and the lowest/highest angle the step may take it to.
  std::vector<std::optional<double>> target_deg;
  std::vector<double> low_deg, high_deg;
};

struct StepProgram {
  std::string name;
  std::string source_name;  // plan.toml's path, for located messages
  std::vector<ProgramStep> steps;
  // "accelerometer" | "gyroscope" → "bias" | "scale_error" | "nonorthogonality" → limit.
  std::map<std::string, std::map<std::string, double>> limits;
  bool calibrate_accelerometer = true;
  bool calibrate_gyroscope = true;
  // [stop_early]: "bias" | "scale_error" | "nonorthogonality" → 1σ target of the live
  // accelerometer estimate (SI). Empty: the session runs every step.
  std::map<std::string, double> stop_early;
};

}  // namespace calstand::daemon
