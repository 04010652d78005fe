#pragma once
// ByteStream: a serial line (or pty) file descriptor on an Asio io_context — the one place the
// serial IMU drivers read bytes. Each read is stamped with CLOCK_MONOTONIC nanoseconds as it
// completes; writes are queued and sent in order. With a read interval the line is drained
// once per interval by a timer instead of on every burst of bytes: the kernel keeps the bytes
// meanwhile, and the daemon wakes once per interval instead of once per USB or pty burst.
//
// Lifetime: the stream owns the fd. close() cancels pending operations; after it returns no
// handler of this stream calls back (handlers still queued see the closed flag and return).
// Everything runs on the io_context's thread.

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "common/monotonic_clock.hpp"

namespace calstand::drivers {

// CLOCK_MONOTONIC in nanoseconds: the one clock of every sample timestamp.
inline int64_t monotonic_ns() { return calstand::monotonic_now_ns(); }

// The config's `imu.read_interval_ms` as a duration.
std::chrono::nanoseconds read_interval(double read_interval_ms);

class ByteStream {
 public:
  using DataHandler = std::function<void(std::span<const uint8_t> bytes, int64_t t_ns)>;
  using ErrorHandler = std::function<void(const std::string& what)>;

  ByteStream(boost::asio::io_context& io, int fd, std::string name,
             std::chrono::nanoseconds read_interval = std::chrono::nanoseconds::zero());
  ~ByteStream();
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;

  // Starts the read loop. on_error is called once when the line fails (EOF, EIO) and the
  // loop ends.
  void start(DataHandler on_data, ErrorHandler on_error);
  void write(std::string bytes);
  // A best-effort immediate non-blocking write, for a last command before close().
  void write_now(std::string_view bytes);
  void close();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace calstand::drivers
