#include "sim_stand/socketcan_writer.hpp"

#include <linux/can.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace calstand::sim {

Result<SocketCanWriter> SocketCanWriter::open(const std::string& interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return Error{"SocketCAN is not available on this kernel (socket(PF_CAN): " +
                 std::string(std::strerror(errno)) +
                 "); use transport = \"slcan\" or \"serial\" in [imu]"};
  }
  ifreq ifr{};
  if (interface.empty() || interface.size() >= sizeof ifr.ifr_name) {
    ::close(fd);
    return Error{"imu.interface: a CAN interface name such as can0 or vcan0 is required"};
  }
  std::strncpy(ifr.ifr_name, interface.c_str(), sizeof ifr.ifr_name - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return Error{"CAN interface " + interface + ": " + why};
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return Error{"bind " + interface + ": " + why};
  }
  return SocketCanWriter(fd);
}

SocketCanWriter::~SocketCanWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void SocketCanWriter::send(const std::vector<protocol::CanFrame>& frames) {
  for (const protocol::CanFrame& f : frames) {
    can_frame cf{};
    cf.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.rtr ? CAN_RTR_FLAG : 0u);
    cf.can_dlc = f.dlc;
    std::memcpy(cf.data, f.data.data(), 8);
    if (::write(fd_, &cf, sizeof cf) != static_cast<ssize_t>(sizeof cf)) ++dropped_;
  }
}

}  // namespace calstand::sim
