#pragma once
// A pseudo-terminal the simulator serves a serial device on: the simulator keeps the master
// side, clients (standd, mbpoll, python-can) open the slave path as if it were /dev/ttyUSB0.
//
// The simulator also keeps the slave side open itself, in raw mode: then the line discipline
// never echoes or translates ('\r' → '\n') what it writes before a client configures the
// port, and the master does not see EIO/hang-up between clients. Optionally a symlink (the
// configured device path, e.g. /tmp/calstand-sim/imu-slcan) points at the slave; it is
// removed again by the destructor. Only a symlink is ever replaced, never a real file.

#include <string>

#include "common/result.hpp"

namespace calstand::sim {

class Pty {
 public:
  static Result<Pty> open(const std::string& link_path = "");
  Pty(Pty&& other) noexcept;
  Pty& operator=(Pty&&) = delete;
  Pty(const Pty&) = delete;
  ~Pty();

  int master_fd() const { return master_; }  // non-blocking
  const std::string& slave_path() const { return slave_path_; }
  const std::string& link_path() const { return link_; }

 private:
  Pty() = default;
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string link_;
};

}  // namespace calstand::sim
