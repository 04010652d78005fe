#pragma once
// Sends CAN frames on a SocketCAN interface (AF_CAN raw socket), for an [imu] with
// transport = "socketcan". Where the kernel has no CAN support (containers, this CI) open()
// fails with a message that says so; nothing falls back silently.

#include <string>
#include <vector>

#include "common/result.hpp"
#include "protocol/can_frame.hpp"

namespace calstand::sim {

class SocketCanWriter {
 public:
  static Result<SocketCanWriter> open(const std::string& interface);
  SocketCanWriter(SocketCanWriter&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  SocketCanWriter(const SocketCanWriter&) = delete;
  ~SocketCanWriter();

  // Frames the interface queue could not take are counted, not retried (a full bus drops).
  void send(const std::vector<protocol::CanFrame>& frames);
  uint64_t dropped() const { return dropped_; }

 private:
  explicit SocketCanWriter(int fd) : fd_(fd) {}
  int fd_ = -1;
  uint64_t dropped_ = 0;
};

}  // namespace calstand::sim
