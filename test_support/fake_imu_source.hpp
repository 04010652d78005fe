#pragma once
// FakeImuSource: an ImuSource that samples a FakeStand at a fixed rate on the io_context (a
// steady_timer), with an injected stall (no samples after the Nth) for the daemon's stall
// detection, and a power cut (power_off_for: the stream ends with an error, and start() fails
// until the power is back) for its recovery. Timestamps are CLOCK_MONOTONIC like the real
// sources. stop() then start() again resumes the stream.

#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <optional>

#include "drivers/imu_source.hpp"
#include "test_support/fake_stand.hpp"

namespace calstand::drivers {

struct FakeImuOptions {
  double rate_hz = 200.0;
  std::optional<uint64_t> stall_after_samples;
  bool fail_start = false;
};

class FakeImuSource final : public ImuSource {
 public:
  FakeImuSource(std::shared_ptr<FakeStand> stand, FakeImuOptions options = {});
  ~FakeImuSource() override;

  Result<void> start(boost::asio::io_context& io, SampleHandler on_sample,
                     ErrorHandler on_error) override;
  void stop() override;
  ImuStats stats() const override { return stats_; }
  std::string describe() const override { return "fake imu"; }
  // io_context thread: the device goes away for off_ms.
  void power_off_for(int64_t off_ms);

 private:
  void arm();
  void tick();

  std::shared_ptr<FakeStand> stand_;
  FakeImuOptions options_;
  std::unique_ptr<boost::asio::steady_timer> timer_;
  SampleHandler on_sample_;
  ErrorHandler on_error_;
  ImuStats stats_;
  int64_t next_ns_ = 0;
  int64_t off_until_ns_ = 0;
  bool running_ = false;
};

}  // namespace calstand::drivers
