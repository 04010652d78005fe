#include "drivers/slcan_imu.hpp"

#include <unistd.h>

#include <stdexcept>

#include "drivers/byte_stream.hpp"
#include "drivers/serial_port.hpp"

namespace calstand::drivers {

SlcanImu::SlcanImu(config::ImuConfig config, std::vector<protocol::CanSignalSpec> signals)
    : config_(std::move(config)), decoder_(std::move(signals), config_.sample_frame) {
  if (auto ok = check_inertial_quantities(decoder_.assembler().configured()); !ok) {
    throw std::invalid_argument(ok.error().message);
  }
}

SlcanImu::~SlcanImu() { stop(); }

std::string SlcanImu::describe() const {
  return "slcan " + (device_path_.empty() ? config_.device : device_path_) + " " +
         std::to_string(config_.baud) + " baud, CAN " + std::to_string(config_.can_bitrate) +
         " bit/s";
}

Result<void> SlcanImu::start(boost::asio::io_context& io, SampleHandler on_sample,
                             ErrorHandler on_error) {
  if (stream_) return Error{describe() + ": already started"};
  auto bitrate = protocol::slcan_bitrate_command(config_.can_bitrate);
  if (!bitrate) return bitrate.error();
  auto fd = open_imu_line(config_.device, config_.baud, device_path_);
  if (!fd) return fd.error();
  on_sample_ = std::move(on_sample);
  on_error_ = std::move(on_error);
  stream_ = std::make_unique<ByteStream>(io, *fd, "IMU " + device_path_,
                                         read_interval(config_.read_interval_ms));
  stream_->start([this](std::span<const uint8_t> b, int64_t t_ns) { on_bytes(b, t_ns); },
                 [this](const std::string& what) {
                   if (running_ && on_error_) on_error_(Error{what});
                 });
  stream_->write(protocol::slcan_close_command());
  stream_->write(*bitrate);
  stream_->write(protocol::slcan_open_command());
  running_ = true;
  return success();
}

void SlcanImu::stop() {
  running_ = false;
  if (!stream_) return;
  // Best effort: tell the adapter to stop sending (the next start sends "C" first anyway).
  stream_->write_now(protocol::slcan_close_command());
  stream_->close();
  stream_.reset();
}

void SlcanImu::on_bytes(std::span<const uint8_t> bytes, int64_t t_ns) {
  decoder_.feed(bytes, t_ns, [&](const protocol::AssembledSample& a) {
    stamper_.add(make_imu_sample(a.values, a.present, t_ns));
    return true;
  });
  stamper_.flush(t_ns, decoder_.stats().rate_hz, [&](const ImuSample& s) {
    if (!running_) return false;  // stop() was called from a handler
    if (on_sample_) on_sample_(s);
    return running_;
  });
}

ImuStats SlcanDecoder::stats() const {
  const auto& p = parser_.counters();
  const auto& a = assembler_.counters();
  ImuStats s;
  s.frames = p.frames;
  s.samples = a.samples;
  s.errors = p.bad_lines + p.nacks + a.short_frames;
  s.lost = a.lost + a.incomplete;
  s.rate_hz = rate_.rate_hz(monotonic_ns());
  return s;
}

ImuStats SlcanImu::stats() const { return decoder_.stats(); }

}  // namespace calstand::drivers
