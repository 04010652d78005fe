#include "session/stop_rule.hpp"

namespace calstand::daemon {

StepTriads step_triads(const ProgramStep& step, bool calibrate_accelerometer,
                       bool calibrate_gyroscope) {
  StepTriads t;
  if (step.allan_record) return t;
  if (step.kind == ProgramStep::Kind::rate_step) {
    t.gyroscope = calibrate_gyroscope;
  } else {
    t.accelerometer = calibrate_accelerometer;
    t.gyroscope = calibrate_gyroscope && !calibrate_accelerometer;
  }
  return t;
}

bool skip_step(const StepTriads& informs, const TriadProgress& accelerometer,
               const TriadProgress& gyroscope) {
  const bool acc_targeted = accelerometer.calibrated && accelerometer.targeted;
  const bool gyro_targeted = gyroscope.calibrated && gyroscope.targeted;
  if (!acc_targeted && !gyro_targeted) return false;
  if (!informs.any())
    return (!acc_targeted || accelerometer.met) && (!gyro_targeted || gyroscope.met);
  return (!informs.accelerometer || accelerometer.satisfied()) &&
         (!informs.gyroscope || gyroscope.satisfied());
}

}  // namespace calstand::daemon
