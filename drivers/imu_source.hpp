#pragma once
// ImuSource: a stream of IMU samples on the daemon's io_context, whatever the transport
// (SLCAN on a serial line, SocketCAN, binary serial).
//
// Lifecycle: start() opens the device and begins reading on the io_context; samples and
// errors are delivered by the callbacks on that io_context's thread; stop() closes the device
// and no callback runs after it returns. stop() (or destroy) a source before the io_context it
// was started on: its descriptor belongs to that context. Timestamps are int64 nanoseconds on
// CLOCK_MONOTONIC, taken when the bytes that complete the sample arrive (kernel timestamps on
// SocketCAN).

#include <Eigen/Core>
#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/result.hpp"

namespace calstand::drivers {

struct ImuSample {
  int64_t t_ns = 0;
  Eigen::Vector3d acc_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  std::optional<double> temperature_c;
  std::optional<uint32_t> counter;
};

struct ImuStats {
  uint64_t frames = 0;   // frames decoded
  uint64_t samples = 0;  // samples completed
  uint64_t errors = 0;   // malformed lines / frames, checksum failures, bus errors
  uint64_t lost = 0;     // samples missing by the counter signal
  double rate_hz = 0.0;  // samples per second over the last second or so
};

class ImuSource {
 public:
  using SampleHandler = std::function<void(const ImuSample&)>;
  using ErrorHandler = std::function<void(const Error&)>;  // link lost, bus-off, …

  virtual ~ImuSource() = default;
  ImuSource(const ImuSource&) = delete;
  ImuSource& operator=(const ImuSource&) = delete;

  virtual Result<void> start(boost::asio::io_context& io, SampleHandler on_sample,
                             ErrorHandler on_error) = 0;
  virtual void stop() = 0;
  virtual ImuStats stats() const = 0;
  virtual std::string describe() const = 0;

 protected:
  ImuSource() = default;
};

}  // namespace calstand::drivers
