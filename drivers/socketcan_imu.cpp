#include "drivers/socketcan_imu.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <boost/asio/posix/stream_descriptor.hpp>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "drivers/byte_stream.hpp"
#include "drivers/socketcan_frame.hpp"

namespace calstand::drivers {

namespace {

int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

Result<int> open_can_socket(const std::string& interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT) {
      return Error{
          "SocketCAN unavailable: the kernel has no AF_CAN support (socket: Address "
          "family not supported)"};
    }
    return Error{std::string("SocketCAN: socket: ") + std::strerror(errno)};
  }
  auto fail = [&](const std::string& what) {
    Error e{"SocketCAN " + interface + ": " + what + ": " + std::strerror(errno)};
    ::close(fd);
    return e;
  };
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    ::close(fd);
    return Error{"SocketCAN: interface name \"" + interface + "\" is empty or too long"};
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("no such interface");
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    return fail("error filter");
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) return fail("SO_TIMESTAMP");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  return fd;
}

}  // namespace

struct SocketCanImu::Impl : std::enable_shared_from_this<SocketCanImu::Impl> {
  Impl(boost::asio::io_context& io, int fd, const std::vector<protocol::CanSignalSpec>& signals,
       uint32_t sample_frame)
      : sd(io, fd), assembler(signals, sample_frame) {}

  void wait() {
    sd.async_wait(boost::asio::posix::stream_descriptor::wait_read,
                  [self = shared_from_this()](const boost::system::error_code& ec) {
                    self->on_readable(ec);
                  });
  }

  void on_readable(const boost::system::error_code& ec) {
    if (!running) return;
    if (ec) {
      running = false;
      if (on_error) on_error(Error{"SocketCAN: " + ec.message()});
      return;
    }
    // Drain what is queued; each recvmsg is one frame with its kernel timestamp.
    for (int i = 0; i < 256 && running; ++i) {
      can_frame frame{};
      iovec iov{&frame, sizeof frame};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(sd.native_handle(), &msg, 0);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        running = false;
        if (on_error) on_error(Error{std::string("SocketCAN: recvmsg: ") + std::strerror(errno)});
        return;
      }
      if (static_cast<size_t>(n) < sizeof frame) {
        ++errors;
        continue;
      }
      const int64_t now_mono = clock_ns(CLOCK_MONOTONIC);
      int64_t t_ns = now_mono;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
          timeval tv{};
          std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
          const int64_t stamp = int64_t{tv.tv_sec} * 1'000'000'000 + int64_t{tv.tv_usec} * 1000;
          t_ns = realtime_to_monotonic_ns(stamp, clock_ns(CLOCK_REALTIME), now_mono);
        }
      }
      if (auto cond = decode_error_frame(frame)) {
        ++errors;
        if (cond->bus_off && on_error) on_error(Error{"SocketCAN: " + cond->describe()});
        continue;
      }
      auto f = from_linux_frame(frame);
      if (!f) {
        ++errors;
        continue;
      }
      ++frames;
      auto s = assembler.on_frame(*f);
      if (!s) continue;
      rate.on_sample(t_ns);
      if (on_sample) on_sample(make_imu_sample(s->values, s->present, t_ns));
    }
    if (running) wait();
  }

  boost::asio::posix::stream_descriptor sd;
  protocol::SampleAssembler assembler;
  RateMeter rate;
  uint64_t frames = 0, errors = 0;
  bool running = true;
  SampleHandler on_sample;
  ErrorHandler on_error;
};

SocketCanImu::SocketCanImu(config::ImuConfig config, std::vector<protocol::CanSignalSpec> signals)
    : config_(std::move(config)), signals_(std::move(signals)) {
  // Validate the map now, as the other transports do.
  protocol::SampleAssembler check(signals_, config_.sample_frame);
  if (auto ok = check_inertial_quantities(check.configured()); !ok) {
    throw std::invalid_argument(ok.error().message);
  }
}

SocketCanImu::~SocketCanImu() { stop(); }

Result<void> SocketCanImu::start(boost::asio::io_context& io, SampleHandler on_sample,
                                 ErrorHandler on_error) {
  if (impl_) return Error{describe() + ": already started"};
  auto fd = open_can_socket(config_.interface);
  if (!fd) return fd.error();
  impl_ = std::make_shared<Impl>(io, *fd, signals_, config_.sample_frame);
  impl_->on_sample = std::move(on_sample);
  impl_->on_error = std::move(on_error);
  impl_->wait();
  return success();
}

void SocketCanImu::stop() {
  if (!impl_) return;
  final_stats_ = stats();
  impl_->running = false;
  boost::system::error_code ignored;
  impl_->sd.cancel(ignored);
  impl_->sd.close(ignored);
  impl_.reset();
}

ImuStats SocketCanImu::stats() const {
  if (!impl_) return final_stats_;
  ImuStats s;
  const auto& a = impl_->assembler.counters();
  s.frames = impl_->frames;
  s.samples = a.samples;
  s.errors = impl_->errors + a.short_frames;
  s.lost = a.lost + a.incomplete;
  s.rate_hz = impl_->rate.rate_hz(monotonic_ns());
  return s;
}

}  // namespace calstand::drivers
