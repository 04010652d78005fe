#pragma once
// SerialImu: an IMU that streams the binary frames of [imu.serial_frame] over
// (docs/configuration.md) a serial line (or a pty). Same line handling as SlcanImu (ByteStream,
// termios for ptys, libserialport otherwise), no host commands. Frames failing their checksum count
// as errors; bytes skipped while resynchronising are not errors by themselves (a stream joined
// mid-frame starts with some). A `counter` field, if configured, detects lost samples (it wraps at
// 2^(8·field size)). Timestamps: CLOCK_MONOTONIC at the read that completed the frame.
// Stale bytes: open_serial_fd flushes the line and discards a first read right after the
// open; start() may follow stop() again.

#include <memory>
#include <optional>

#include "config/stand_config.hpp"
#include "drivers/chunk_stamper.hpp"
#include "drivers/imu_common.hpp"
#include "drivers/imu_source.hpp"
#include "protocol/counter_tracker.hpp"
#include "protocol/serial_frame.hpp"

namespace calstand::drivers {

class ByteStream;

class SerialImuDecoder {
 public:
  // Throws std::invalid_argument for an invalid frame spec or one without the six axes.
  explicit SerialImuDecoder(const protocol::SerialFrameSpec& spec);

  template <typename F>
  void feed(std::span<const uint8_t> bytes, int64_t t_ns, F&& on_sample) {
    parser_.feed(bytes);
    for (protocol::SerialItem it = parser_.next(); it.kind != protocol::SerialKind::need_more;
         it = parser_.next()) {
      if (it.kind != protocol::SerialKind::frame) continue;
      ++samples_;
      if (counter_) {
        const double c = it.values[static_cast<size_t>(protocol::Quantity::counter)];
        counter_->observe(c >= 0 ? static_cast<uint64_t>(c) : 0);
      }
      rate_.on_sample(t_ns);
      if (!on_sample(make_imu_sample(it.values, it.present, t_ns))) return;
    }
  }
  ImuStats stats() const;

 private:
  protocol::SerialFrameParser parser_;
  std::optional<protocol::CounterTracker> counter_;
  RateMeter rate_;
  uint64_t samples_ = 0;
};

class SerialImu final : public ImuSource {
 public:
  // Throws std::invalid_argument when the config has no valid [imu.serial_frame].
  explicit SerialImu(config::ImuConfig config);
  ~SerialImu() override;

  Result<void> start(boost::asio::io_context& io, SampleHandler on_sample,
                     ErrorHandler on_error) override;
  void stop() override;
  ImuStats stats() const override { return decoder_.stats(); }
  std::string describe() const override;

 private:
  config::ImuConfig config_;
  SerialImuDecoder decoder_;
  ChunkStamper stamper_;
  std::unique_ptr<ByteStream> stream_;
  SampleHandler on_sample_;
  ErrorHandler on_error_;
  std::string device_path_;
  bool running_ = false;
};

}  // namespace calstand::drivers
