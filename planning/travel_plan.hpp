#pragma once
// Travel planning: every axis followed through a whole plan, before anything moves.
//
// The problem. A table axis with soft limits [min_deg, max_deg] (its cable wrap) must never
// leave them. Attitudes repeat every 360°, so a static target θ may be reached at any
// equivalent θ + k·360°; a rate step turns its axis much further than its revolutions: it spins
// up at max_accel_dps2, turns at rate while it settles (settle_s, plus a margin for the
// engine's polling and the IMU's steadiness check), acquires whole revolutions, and brakes.
// plan_travel() picks, for every static target and every spin start of every limited axis,
// the equivalent angle that keeps the rest of the plan inside the limits with the least total
// motion (a dynamic programme over the equivalents, exact: the sum of the moves' distances is
// minimal among all choices that fit), and refuses, naming step, axis and angle, what no choice
// can fit. A rate step that leaves its spinning axis's start open (the start angle does not
// change the mean rate) may also start at either end of the window that fits the spin, when
// no equivalent of where the axis is does. A continuous axis (slip rings) has no limits: each
// target is the equivalent nearest to where the axis is, and a spin starts where it stands.
//
// Conventions: angles in degrees in the table's continuous frame (what the encoders read after
// unwrapping), rates in deg/s (sign = direction, right-handed about the axis), accelerations
// in deg/s², times in seconds. Axes are indices in config order (outermost first).
// Pure: no I/O, no clock. The same function serves plan admission (422), `standcal
// plan-check` (exit 3), the session engine (planning again from the angles the table actually
// stands at, on resume and at every session's start) and plan design.
//
// Kinematics of one spin at |rate| v with acceleration a (spin_travel):
//   spin-up  v²/(2a)  in v/a s      at rate  v·(settle_s + rate_margin_s)
//   acquire  360·revolutions        braking  v²/(2a)  in v/a s
// Moves run a trapezoid at max_rate_dps and max_accel_dps2 (move_duration_s); the axes of a
// step move together, so a step's move takes its slowest axis's time.

#include <optional>
#include <string>
#include <vector>

#include "common/located_error.hpp"
#include "config/stand_config.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

// One axis as travel planning sees it.
struct TravelAxis {
  std::string name;
  double min_deg = -180.0, max_deg = 180.0;  // ignored when continuous
  bool continuous = false;
  double max_rate_dps = 0.0;  // move speed (below 1 °/s: 1 °/s, for durations only)
  double max_accel_dps2 = config::kDefaultMaxAccel_dps2;
};

// One step as the table executes it.
struct TravelStep {
  StepKind kind = StepKind::static_step;
  // Per axis: the plan's angle, or nullopt where the step leaves the axis where it is (the
  // spinning axis of a rate step that names no start, every axis of a prompt without angles).
  std::vector<std::optional<double>> angles_deg;
  int rate_axis = -1;  // rate steps
  double rate_dps = 0.0;
  double revolutions = 0.0;
  double settle_s = 0.0;
  double dwell_s = 0.0;  // static and prompt steps
  int line = 0;          // where the step starts in the plan's source, for messages
};

struct TravelOptions {
  // Time at rate beyond settle_s that the envelope allows: the engine notices "at rate" and
  // the end of the acquisition one poll late, judges the IMU steady over a window, and the
  // stop command takes a Modbus round trip to land. The runtime guard covers the rest.
  double rate_margin_s = 1.0;
};

struct TravelRequest {
  std::string source_name;  // the plan's file, for messages ("FILE:LINE: step[N]…")
  std::vector<TravelAxis> axes;
  std::vector<TravelStep> steps;
  std::vector<double> start_deg;  // where the table stands, per axis (missing: 0)
  int first_step = 0;             // plan from this step on (a resumed session)
  TravelOptions options;
};

struct StepTravel {
  // Per axis, the absolute angle the engine moves to before the step; nullopt: no move.
  std::vector<std::optional<double>> target_deg;
  // Per axis, every angle the axis passes during the step (its move included) …
  std::vector<double> low_deg, high_deg;
  // … and the nominal angle it stands at when the step ends.
  std::vector<double> end_deg;
  int spin_axis = -1;       // rate steps: the spinning axis …
  double spin_deg = 0.0;    // … and the signed angle it turns, spin-up to standstill
  double move_s = 0.0;      // the step's move
  double duration_s = 0.0;  // move, settling and acquisition (operator time not counted)
};

struct TravelRefusal {
  int step = -1;  // index into TravelRequest::steps
  int axis = -1;
  double angle_deg = 0;  // the angle the axis would reach
  LocatedError error;    // "FILE:LINE: step[N].angles_deg.AXIS: …"
};

struct TravelPlan {
  // One entry per request step; the entries before first_step are empty.
  std::vector<StepTravel> steps;
  double duration_s = 0.0;               // from first_step to the end
  std::optional<TravelRefusal> refusal;  // set: the plan does not fit, steps is empty
  bool ok() const { return !refusal.has_value(); }
};

TravelPlan plan_travel(const TravelRequest& request);

// The signed angle a spin turns from standstill to standstill (header formula).
double spin_travel_deg(double rate_dps, double revolutions, double settle_s, double max_accel_dps2,
                       double rate_margin_s);
// The time of a move of `distance_deg` with a trapezoid profile (a triangle when short).
double move_duration_s(double distance_deg, double max_rate_dps, double max_accel_dps2);

// The stand's axes (config order) and a parsed plan's steps in their terms. Throws
// LocatedError for an axis name the stand lacks (validate_plan_against_stand says it first).
std::vector<TravelAxis> travel_axes(const config::TableConfig& table);
std::vector<TravelStep> travel_steps(const Plan& plan, const config::TableConfig& table);

}  // namespace calstand::plans
