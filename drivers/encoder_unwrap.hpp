#pragma once
// EncoderUnwrap: a single-turn encoder register (0 ≤ reading < modulo_deg, the config's
// `encoder = {…, modulo_deg = 360.0}`) turned into the continuous angle everything above the
// driver works with.
//
// Each reading is taken as the equivalent (reading + k·modulo) nearest to the previous
// unwrapped angle: right as long as the axis turns less than half a modulo between two reads,
// which polling at poll_interval_ms guarantees for any table (180° in 50 ms is 3600 °/s).
// The first reading has no previous one: on a continuous axis it is taken within
// [−modulo/2, modulo/2), on a limited axis as the equivalent nearest the middle of its
// travel (config loading refuses a limited travel wider than one modulo, where that would be
// ambiguous). forget() drops the history after the link was lost: a limited axis is then
// placed by its travel again, a continuous one keeps its last angle as the guess.
// Targets go the other way: wrap() gives the register value for an angle.
// Pure: no I/O, no clock.

#include <optional>

namespace calstand::drivers {

class EncoderUnwrap {
 public:
  EncoderUnwrap(double modulo_deg, double min_deg, double max_deg, bool continuous)
      : modulo_(modulo_deg), min_(min_deg), max_(max_deg), continuous_(continuous) {}

  double unwrap(double reading_deg);
  void forget();
  // angle modulo modulo_deg, in [0, modulo_deg).
  double wrap(double angle_deg) const;
  double modulo_deg() const { return modulo_; }

 private:
  double modulo_, min_, max_;
  bool continuous_;
  std::optional<double> last_deg_;
};

}  // namespace calstand::drivers
