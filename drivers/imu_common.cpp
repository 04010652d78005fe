#include "drivers/imu_common.hpp"

#include <string>

namespace calstand::drivers {

using protocol::Quantity;

ImuSample make_imu_sample(const protocol::QuantityValues& v,
                          std::bitset<protocol::kQuantityCount> present, int64_t t_ns) {
  auto at = [&](Quantity q) { return v[static_cast<size_t>(q)]; };
  ImuSample s;
  s.t_ns = t_ns;
  s.acc_mps2 = {at(Quantity::acc_x), at(Quantity::acc_y), at(Quantity::acc_z)};
  s.gyro_radps = {at(Quantity::gyro_x), at(Quantity::gyro_y), at(Quantity::gyro_z)};
  if (present[static_cast<size_t>(Quantity::temperature)]) s.temperature_c = at(Quantity::temperature);
  if (present[static_cast<size_t>(Quantity::counter)]) {
    const double c = at(Quantity::counter);
    s.counter = c >= 0 && c < 4294967296.0 ? static_cast<uint32_t>(c) : 0u;
  }
  return s;
}

void RateMeter::on_sample(int64_t t_ns) {
  if (!started_) {
    started_ = true;
    window_start_ns_ = t_ns;
    in_window_ = 0;
    return;
  }
  ++in_window_;
  const int64_t dt = t_ns - window_start_ns_;
  if (dt >= 1'000'000'000) {
    rate_hz_ = static_cast<double>(in_window_) * 1e9 / static_cast<double>(dt);
    window_start_ns_ = t_ns;
    in_window_ = 0;
  } else if (rate_hz_ == 0.0 && dt > 0 && in_window_ >= 2) {
    rate_hz_ = static_cast<double>(in_window_) * 1e9 / static_cast<double>(dt);
  }
}

Result<void> check_inertial_quantities(std::bitset<protocol::kQuantityCount> configured) {
  std::string missing;
  for (Quantity q : {Quantity::acc_x, Quantity::acc_y, Quantity::acc_z, Quantity::gyro_x,
                     Quantity::gyro_y, Quantity::gyro_z}) {
    if (!configured[static_cast<size_t>(q)]) {
      missing += (missing.empty() ? "" : ", ") + std::string(protocol::to_string(q));
    }
  }
  if (!missing.empty()) return Error{"the IMU signal map has no " + missing};
  return success();
}

}  // namespace calstand::drivers
