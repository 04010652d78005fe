#include "drivers/serial_imu.hpp"

#include <bitset>
#include <stdexcept>

#include "drivers/byte_stream.hpp"
#include "drivers/serial_port.hpp"

namespace calstand::drivers {

namespace {

const protocol::SerialFrameSpec& frame_spec(const config::ImuConfig& c) {
  if (!c.serial_frame) throw std::invalid_argument("imu transport serial needs [imu.serial_frame]");
  return *c.serial_frame;
}

}  // namespace

SerialImuDecoder::SerialImuDecoder(const protocol::SerialFrameSpec& spec) : parser_(spec) {
  std::bitset<protocol::kQuantityCount> configured;
  for (const protocol::SerialField& f : spec.fields) {
    configured.set(static_cast<size_t>(f.quantity));
    if (f.quantity == protocol::Quantity::counter)
      counter_.emplace(8 * protocol::field_size(f.type));
  }
  if (auto ok = check_inertial_quantities(configured); !ok) {
    throw std::invalid_argument("[imu.serial_frame]: " + ok.error().message);
  }
}

ImuStats SerialImuDecoder::stats() const {
  ImuStats s;
  s.frames = parser_.counters().frames;
  s.samples = samples_;
  s.errors = parser_.counters().checksum_errors;
  s.lost = counter_ ? counter_->lost() : 0;
  s.rate_hz = rate_.rate_hz(monotonic_ns());
  return s;
}

SerialImu::SerialImu(config::ImuConfig config)
    : config_(std::move(config)), decoder_(frame_spec(config_)) {}

SerialImu::~SerialImu() { stop(); }

std::string SerialImu::describe() const {
  return "serial " + (device_path_.empty() ? config_.device : device_path_) + " " +
         std::to_string(config_.baud) + " baud";
}

Result<void> SerialImu::start(boost::asio::io_context& io, SampleHandler on_sample,
                              ErrorHandler on_error) {
  if (stream_) return Error{describe() + ": already started"};
  auto fd = open_imu_line(config_.device, config_.baud, device_path_);
  if (!fd) return fd.error();
  on_sample_ = std::move(on_sample);
  on_error_ = std::move(on_error);
  running_ = true;
  stream_ = std::make_unique<ByteStream>(io, *fd, "IMU " + device_path_,
                                         read_interval(config_.read_interval_ms));
  stream_->start(
      [this](std::span<const uint8_t> b, int64_t t_ns) {
        decoder_.feed(b, t_ns, [&](const ImuSample& s) {
          stamper_.add(s);
          return true;
        });
        stamper_.flush(t_ns, decoder_.stats().rate_hz, [&](const ImuSample& s) {
          if (!running_) return false;
          if (on_sample_) on_sample_(s);
          return running_;
        });
      },
      [this](const std::string& what) {
        if (running_ && on_error_) on_error_(Error{what});
      });
  return success();
}

void SerialImu::stop() {
  running_ = false;
  if (!stream_) return;
  stream_->close();
  stream_.reset();
}

}  // namespace calstand::drivers
