#pragma once
// The order-aware early-stop rule of [stop_early] (docs/plans.md, "Stopping early"): which of a
// session's remaining steps run once some triad has met its 1σ targets. Pure: no clock, no I/O.
//
// A step informs the triads that calibrate from it: a static or prompt step the accelerometer
// (and, when the plan does not calibrate the accelerometer, the gyroscope, which then has only
// their Earth rate); a rate step the gyroscope; a noise recording (record = "allan") neither.
// A triad is satisfied when the plan gives it targets and its live estimate meets them.
//   - A step that informs a triad is skipped only when every triad it informs is satisfied:
//     static steps keep running while the accelerometer is unmet, rate steps while the
//     gyroscope is, and every step of a calibrated triad without targets runs (it never counts
//     as met, so a demanding user's untargeted triad is not starved by the other's targets).
//   - A step that informs no triad (a recording, a rate step of an accelerometer-only plan) is
//     skipped once every triad with targets is satisfied, as the whole rest of the plan was
//     before both triads had targets.
// The session ends when every remaining step is skipped.
// Static rows also carry Earth rate into the gyroscope's re-solve; on a plan with rate steps
// that is a small share of a MEMS gyroscope's information, and the rule ignores it: the
// gyroscope's targets are judged on the real re-solve, so a skipped static row can delay their
// being met, never fake it.

#include "session/step_program.hpp"

namespace calstand::daemon {

struct TriadProgress {
  bool calibrated = false;  // the plan's calibrate names it
  bool targeted = false;    // [stop_early] gives it targets
  bool met = false;         // its live estimate meets them now
  bool satisfied() const { return calibrated && targeted && met; }
};

struct StepTriads {
  bool accelerometer = false, gyroscope = false;
  bool any() const { return accelerometer || gyroscope; }
};

// The calibrated triads a step informs (above).
StepTriads step_triads(const ProgramStep& step, bool calibrate_accelerometer,
                       bool calibrate_gyroscope);

// Whether the session skips `step` now, given each triad's progress. Never skips a step when no
// triad has targets.
bool skip_step(const StepTriads& informs, const TriadProgress& accelerometer,
               const TriadProgress& gyroscope);

}  // namespace calstand::daemon
