#include "drivers/encoder_unwrap.hpp"

#include <cmath>

namespace calstand::drivers {

namespace {
double nearest_equivalent(double reading, double near, double modulo) {
  return reading + modulo * std::round((near - reading) / modulo);
}
}  // namespace

double EncoderUnwrap::unwrap(double reading_deg) {
  double near = 0.0;
  if (last_deg_) {
    near = *last_deg_;
  } else if (!continuous_) {
    near = 0.5 * (min_ + max_);
  }
  const double angle = nearest_equivalent(reading_deg, near, modulo_);
  last_deg_ = angle;
  return angle;
}

void EncoderUnwrap::forget() {
  if (!continuous_) last_deg_.reset();
}

double EncoderUnwrap::wrap(double angle_deg) const {
  double w = std::fmod(angle_deg, modulo_);
  if (w < 0) w += modulo_;
  if (w >= modulo_) w = 0.0;  // fmod of a value just below 0 can round up to the modulo
  return w;
}

}  // namespace calstand::drivers
