#include "test_support/fake_imu_source.hpp"

#include <chrono>

namespace calstand::drivers {

FakeImuSource::FakeImuSource(std::shared_ptr<FakeStand> stand, FakeImuOptions options)
    : stand_(std::move(stand)), options_(options) {}

FakeImuSource::~FakeImuSource() { stop(); }

Result<void> FakeImuSource::start(boost::asio::io_context& io, SampleHandler on_sample,
                                  ErrorHandler on_error) {
  if (options_.fail_start) return Error{"fake imu: device not found (injected)"};
  if (monotonic_now_ns() < off_until_ns_) return Error{"fake imu: device not found (powered off)"};
  timer_ = std::make_unique<boost::asio::steady_timer>(io);
  on_sample_ = std::move(on_sample);
  on_error_ = std::move(on_error);
  running_ = true;
  next_ns_ = monotonic_now_ns();
  arm();
  return success();
}

void FakeImuSource::power_off_for(int64_t off_ms) {
  off_until_ns_ = monotonic_now_ns() + off_ms * 1'000'000;
  if (!running_) return;
  running_ = false;
  if (timer_) timer_->cancel();
  if (on_error_) on_error_(Error{"fake imu: end of stream (powered off)"});
}

void FakeImuSource::stop() {
  running_ = false;
  if (timer_) timer_->cancel();
}

void FakeImuSource::arm() {
  // Samples are stamped on a regular grid; the timer fires in batches of a few ms so that a
  // 1 kHz fake does not cost a wake-up per sample.
  timer_->expires_after(std::chrono::milliseconds(5));
  timer_->async_wait([this](const boost::system::error_code& ec) {
    if (ec || !running_) return;
    tick();
    if (running_) arm();
  });
}

void FakeImuSource::tick() {
  const int64_t now = monotonic_now_ns();
  const auto period_ns = static_cast<int64_t>(1e9 / options_.rate_hz);
  while (next_ns_ <= now && running_) {
    if (options_.stall_after_samples && stats_.samples >= *options_.stall_after_samples) return;
    ImuSample s;
    s.t_ns = next_ns_;
    stand_->imu_sample(next_ns_, s.acc_mps2, s.gyro_radps);
    s.counter = static_cast<uint32_t>(stats_.samples);
    ++stats_.frames;
    ++stats_.samples;
    stats_.rate_hz = options_.rate_hz;
    next_ns_ += period_ns;
    on_sample_(s);
  }
}

}  // namespace calstand::drivers
