#pragma once
// SlcanImu: an IMU on a CAN bus seen through an SLCAN (Lawicel) serial adapter.
//
// start() resolves the device (path or usb:VID:PID[:SERIAL]), opens it raw at `baud`
// (termios for ptys, libserialport otherwise), sends the host commands "C\r" (close, in case
// the adapter was left open), "Sn\r" (the bitrate) and "O\r" (open), then decodes the text
// with protocol::SlcanParser and assembles samples with protocol::SampleAssembler. A sample is
// stamped with CLOCK_MONOTONIC at the read that completed it, spread back at the sample period
// when one read completes several (ChunkStamper). Malformed lines, NACKs and
// short frames count as errors and are skipped; a failing line (EOF, EIO) is reported through
// on_error once and reading stops. stop() sends "C\r" best-effort and closes the line; start()
// may follow again (the daemon reopens a line that failed).
// Stale bytes: open_serial_fd flushes the line and discards what a first read finds right
// after the open, so no sample that waited in the line is stamped as new.

#include <memory>
#include <vector>

#include "config/stand_config.hpp"
#include "drivers/chunk_stamper.hpp"
#include "drivers/imu_common.hpp"
#include "drivers/imu_source.hpp"
#include "protocol/sample_assembler.hpp"
#include "protocol/slcan.hpp"

namespace calstand::drivers {

class ByteStream;

// The decoding half, without a line: SLCAN text → frames → samples. Used by SlcanImu, the
// benchmark and tests.
class SlcanDecoder {
 public:
  SlcanDecoder(std::vector<protocol::CanSignalSpec> signals, uint32_t sample_frame)
      : assembler_(std::move(signals), sample_frame) {}

  // Calls on_sample(const protocol::AssembledSample&) for each sample the bytes complete;
  // stops early when it returns false.
  template <typename F>
  void feed(std::span<const uint8_t> bytes, int64_t t_ns, F&& on_sample) {
    parser_.feed(bytes.data(), bytes.size());
    for (protocol::SlcanItem it = parser_.next(); it.kind != protocol::SlcanKind::need_more;
         it = parser_.next()) {
      if (it.kind != protocol::SlcanKind::frame) continue;
      auto sample = assembler_.on_frame(it.frame);
      if (!sample) continue;
      rate_.on_sample(t_ns);
      if (!on_sample(*sample)) return;
    }
  }

  ImuStats stats() const;
  const protocol::SampleAssembler& assembler() const { return assembler_; }

 private:
  protocol::SlcanParser parser_;
  protocol::SampleAssembler assembler_;
  RateMeter rate_;
};

class SlcanImu final : public ImuSource {
 public:
  // `signals`: the resolved signal map (config and DBC merged). Throws std::invalid_argument
  // for a map the assembler rejects or that lacks an inertial quantity.
  SlcanImu(config::ImuConfig config, std::vector<protocol::CanSignalSpec> signals);
  ~SlcanImu() override;

  Result<void> start(boost::asio::io_context& io, SampleHandler on_sample,
                     ErrorHandler on_error) override;
  void stop() override;
  ImuStats stats() const override;
  std::string describe() const override;

 private:
  void on_bytes(std::span<const uint8_t> bytes, int64_t t_ns);

  config::ImuConfig config_;
  SlcanDecoder decoder_;
  ChunkStamper stamper_;
  std::unique_ptr<ByteStream> stream_;
  bool running_ = false;
  SampleHandler on_sample_;
  ErrorHandler on_error_;
  std::string device_path_;
};

}  // namespace calstand::drivers
