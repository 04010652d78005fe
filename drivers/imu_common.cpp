#include "drivers/imu_common.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "drivers/serial_port.hpp"

namespace calstand::drivers {

using protocol::Quantity;

ImuSample make_imu_sample(const protocol::QuantityValues& v,
                          std::bitset<protocol::kQuantityCount> present, int64_t t_ns) {
  auto at = [&](Quantity q) { return v[static_cast<size_t>(q)]; };
  ImuSample s;
  s.t_ns = t_ns;
  s.acc_mps2 = {at(Quantity::acc_x), at(Quantity::acc_y), at(Quantity::acc_z)};
  s.gyro_radps = {at(Quantity::gyro_x), at(Quantity::gyro_y), at(Quantity::gyro_z)};
  if (present[static_cast<size_t>(Quantity::temperature)])
    s.temperature_c = at(Quantity::temperature);
  if (present[static_cast<size_t>(Quantity::counter)]) {
    const double c = at(Quantity::counter);
    s.counter = c >= 0 && c < 4294967296.0 ? static_cast<uint32_t>(c) : 0u;
  }
  return s;
}

void RateMeter::on_sample(int64_t t_ns) {
  if (!reads_.empty() && reads_.back().t_ns == t_ns) {
    ++reads_.back().samples;  // the same read
  } else {
    reads_.push_back({t_ns, 1});
  }
  last_t_ns_ = t_ns;
  cached_at_ns_ = -1;
  // Keep one read older than the window: the first segment's anchor.
  const auto window_ns = static_cast<int64_t>(kWindow_s * 1e9);
  while (reads_.size() > 2 && reads_[1].t_ns < t_ns - window_ns) reads_.pop_front();
}

double RateMeter::rate_hz(int64_t now_ns) const {
  if (cached_at_ns_ >= 0 && now_ns >= cached_at_ns_ && now_ns - cached_at_ns_ < 50'000'000)
    return cached_hz_;
  cached_hz_ = compute(now_ns);
  cached_at_ns_ = now_ns;
  return cached_hz_;
}

double RateMeter::compute(int64_t now_ns) const {
  if (reads_.size() < 2) return 0.0;
  if (static_cast<double>(now_ns - reads_.back().t_ns) * 1e-9 > kSilence_s) return 0.0;
  const int64_t t0 = reads_.front().t_ns, t1 = reads_.back().t_ns;
  if (t1 <= t0) return 0.0;
  uint64_t after_first = 0;
  for (size_t k = 1; k < reads_.size(); ++k) after_first += reads_[k].samples;
  if (static_cast<double>(t1 - t0) * 1e-9 < kMinSpan_s)
    return static_cast<double>(after_first) * 1e9 / static_cast<double>(t1 - t0);
  // Anchors: the reads nearest to kSegments + 1 evenly spaced times.
  std::vector<size_t> anchors;
  size_t k = 0;
  for (int j = 0; j <= kSegments; ++j) {
    const int64_t want = t0 + (t1 - t0) * j / kSegments;
    while (k + 1 < reads_.size() &&
           std::llabs(reads_[k + 1].t_ns - want) <= std::llabs(reads_[k].t_ns - want))
      ++k;
    if (anchors.empty() || k > anchors.back()) anchors.push_back(k);
  }
  std::vector<double> rates;
  size_t r = 0;
  uint64_t count = 0;
  for (size_t a = 1; a < anchors.size(); ++a) {
    for (r = anchors[a - 1] + 1; r <= anchors[a]; ++r) count += reads_[r].samples;
    const int64_t dt = reads_[anchors[a]].t_ns - reads_[anchors[a - 1]].t_ns;
    if (dt > 0) rates.push_back(static_cast<double>(count) * 1e9 / static_cast<double>(dt));
    count = 0;
  }
  if (rates.empty()) return 0.0;
  std::sort(rates.begin(), rates.end());
  const size_t n = rates.size();
  return n % 2 ? rates[n / 2] : 0.5 * (rates[n / 2 - 1] + rates[n / 2]);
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

Result<int> open_imu_line(const std::string& device, int baud, std::string& device_path) {
  auto path = resolve_device(device);
  if (!path) return Error{"IMU: " + path.error().message};
  device_path = *path;
  auto fd = open_serial_fd(device_path, baud);
  if (!fd) return Error{"IMU: " + fd.error().message};
  return *fd;
}

}  // namespace calstand::drivers
