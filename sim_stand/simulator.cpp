#include "sim_stand/simulator.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/reference.hpp"
#include "common/monotonic_clock.hpp"
#include "config/can_signal_map.hpp"
#include "sim_stand/imu_model.hpp"
#include "sim_stand/imu_stream.hpp"
#include "sim_stand/modbus_server.hpp"
#include "sim_stand/pty.hpp"
#include "sim_stand/register_bank.hpp"
#include "sim_stand/sim_core.hpp"
#include "sim_stand/socketcan_writer.hpp"
#include "sim_stand/table_model.hpp"

namespace calstand::sim {
namespace {

constexpr size_t kMaxQueuedBytes = 64 * 1024;

// A device path from the config that we may symlink: a filesystem path, not usb:VID:PID.
std::string link_target(const std::string& device, bool links) {
  if (!links || device.empty() || device.rfind("usb:", 0) == 0) return "";
  return device;
}

// The CAN signal map exactly as standd's drivers get it (DBC file, then [[imu.signal]]).
std::vector<protocol::CanSignalSpec> can_signals(const config::ImuConfig& imu) {
  if (imu.transport == config::ImuTransport::serial) return {};
  return config::can_signal_map(imu);
}

// The adapter side of SLCAN's host commands: enough for python-can, slcand and standd.
class SlcanCommands {
 public:
  explicit SlcanCommands(bool open) : open_(open) {}
  // Bytes from the host; appends the replies to out.
  void feed(const char* data, size_t n, std::string& out) {
    for (size_t i = 0; i < n; ++i) {
      const char c = data[i];
      if (c != '\r' && c != '\n') {
        if (line_.size() < 64) line_ += c;
        continue;
      }
      if (!line_.empty()) reply(out);
      line_.clear();
    }
  }
  bool open() const { return open_; }

 private:
  void reply(std::string& out) {
    switch (line_[0]) {
      case 'O':
      case 'L':  // listen-only open
        open_ = true;
        out += '\r';
        break;
      case 'C':
        open_ = false;
        out += '\r';
        break;
      case 'V':
        out += "V1013\r";
        break;
      case 'v':
        out += "v1013\r";
        break;
      case 'N':
        out += "NSIM1\r";
        break;
      case 'F':
        out += "F00\r";
        break;
      case 't':
      case 'T':
      case 'r':
      case 'R':
        out += open_ ? "z\r" : "\a";
        break;
      case 'S':
      case 's':
      case 'Z':
      case 'M':
      case 'm':
      case 'X':
      case 'W':
      case 'Q':
      case 'U':
        out += '\r';
        break;
      default:
        out += '\a';
        break;
    }
  }
  bool open_;
  std::string line_;
};

class Simulator {
 public:
  Simulator(const config::StandConfig& stand, const SimConfig& sim, const RunOptions& opt)
      : stand_(stand),
        sim_(sim),
        opt_(opt),
        core_(stand, sim, can_signals(stand.imu)),
        slcan_(!sim.slcan_wait_open) {}

  ~Simulator() {
    if (timer_fd_ >= 0) ::close(timer_fd_);
    if (signal_fd_ >= 0) ::close(signal_fd_);
  }

  Result<void> setup() {
    // Signals arrive through a descriptor so that the loop ends cleanly between requests.
    sigset_t mask;
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    sigaddset(&mask, SIGUSR1);  // power-cycle the stand
    if (::sigprocmask(SIG_BLOCK, &mask, nullptr) != 0) return sys("sigprocmask");
    ::signal(SIGPIPE, SIG_IGN);  // a client that vanishes mid-reply must not kill us
    signal_fd_ = ::signalfd(-1, &mask, SFD_CLOEXEC | SFD_NONBLOCK);
    if (signal_fd_ < 0) return sys("signalfd");

    if (auto ok = open_endpoints(opt_.port.value_or(stand_.table.port)); !ok) return ok;
    // Tick at the sample period, but no faster than the adapter delivers ([sim] delivery_ms,
    // at least 1 ms): at 2 kHz a tick carries 2 samples, with 4 ms deliveries at 1 kHz 4.
    const double tick_s = std::max(1.0 / sim_.imu_rate_hz, sim_.delivery_ms * 1e-3);
    timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    if (timer_fd_ < 0) return sys("timerfd_create");
    itimerspec its{};
    its.it_interval.tv_nsec = static_cast<long>(tick_s * 1e9);
    its.it_value = its.it_interval;
    if (::timerfd_settime(timer_fd_, 0, &its, nullptr) != 0) return sys("timerfd_settime");
    return success();
  }

  // The drive's Modbus server and the IMU's line: at start, and again after a power cycle
  // (the same TCP port, the same device link; a new pty behind it).
  Result<void> open_endpoints(int port) {
    const config::TableConfig& t = stand_.table;
    if (t.transport == config::TableTransport::modbus_tcp) {
      auto s = ModbusServer::tcp("127.0.0.1", port, core_.bank(), sim_.faults, sim_.seed);
      if (!s) return s.error();
      modbus_ = std::move(s.value());
    } else {
      auto p = Pty::open(link_target(t.device, opt_.links));
      if (!p) return Error{"table pty: " + p.error().message};
      table_pty_.emplace(std::move(p.value()));
      auto s = ModbusServer::rtu(table_pty_->master_fd(), table_pty_->slave_path(), t.baud,
                                 t.parity, t.unit_id, core_.bank(), sim_.faults, sim_.seed);
      if (!s) return s.error();
      modbus_ = std::move(s.value());
    }
    const config::ImuConfig& imu = stand_.imu;
    if (imu.transport == config::ImuTransport::socketcan) {
      if (!can_) {
        auto w = SocketCanWriter::open(imu.interface);
        if (!w) return Error{"imu: " + w.error().message};
        can_.emplace(std::move(w.value()));
      }
    } else {
      auto p = Pty::open(link_target(imu.device, opt_.links));
      if (!p) return Error{"imu pty: " + p.error().message};
      imu_pty_.emplace(std::move(p.value()));
    }
    return success();
  }

  // SIGUSR1: the stand loses power for power_off_s. The drives' Modbus server goes (every
  // client with it), the IMU's pty disappears (its user reads EIO), the table holds.
  void power_off() {
    std::fprintf(stderr, "sim_stand: power off for %.1f s\n", sim_.faults.power_off_s);
    const int port = modbus_ ? modbus_->port() : 0;
    keep_counters();
    modbus_.reset();
    table_pty_.reset();
    imu_pty_.reset();
    out_.clear();
    slcan_ = SlcanCommands(!sim_.slcan_wait_open);
    opened_once_ = false;  // a fresh adapter keeps a backlog again
    core_.table().power_cycle();
    powered_ = false;
    off_port_ = port;
    power_on_at_ns_ = monotonic_now_ns() + static_cast<int64_t>(sim_.faults.power_off_s * 1e9);
    std::printf("{\"power\": \"off\"}\n");
    std::fflush(stdout);
  }

  void power_on() {
    if (auto ok = open_endpoints(off_port_); !ok) {
      std::fprintf(stderr, "sim_stand: power on: %s (retrying)\n", ok.error().message.c_str());
      power_on_at_ns_ = monotonic_now_ns() + 200'000'000;
      return;
    }
    powered_ = true;
    std::fprintf(stderr, "sim_stand: power on\n");
    print_ready();
  }

  void keep_counters() {
    if (!modbus_) return;
    const ModbusCounters& m = modbus_->counters();
    for (auto [sum, add] : {std::pair{&kept_.requests, m.requests},
                            {&kept_.replies, m.replies},
                            {&kept_.timeouts, m.timeouts},
                            {&kept_.exceptions, m.exceptions},
                            {&kept_.refused, m.refused},
                            {&kept_.connections, m.connections},
                            {&kept_.dropped, m.dropped}})
      *sum += add;
  }

  void print_ready() const {
    nlohmann::json j;
    j["ready"] = true;
    j["modbus"] = modbus_->endpoint();
    if (table_pty_ && !table_pty_->link_path().empty()) j["modbus_link"] = table_pty_->link_path();
    const char* kind = stand_.imu.transport == config::ImuTransport::slcan ? "slcan:" : "serial:";
    if (imu_pty_) {
      j["imu"] = kind + imu_pty_->slave_path();
      if (!imu_pty_->link_path().empty()) j["imu_link"] = imu_pty_->link_path();
    } else {
      j["imu"] = "socketcan:" + stand_.imu.interface;
    }
    j["rate_hz"] = sim_.imu_rate_hz;
    j["seed"] = sim_.seed;
    j["pid"] = static_cast<int>(::getpid());
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }

  int run() {
    t0_ns_ = monotonic_now_ns();
    std::vector<pollfd> fds;
    while (!stop_) {
      fds.clear();
      fds.push_back({signal_fd_, POLLIN, 0});
      fds.push_back({timer_fd_, POLLIN, 0});
      if (!powered_ && monotonic_now_ns() >= power_on_at_ns_) power_on();
      if (imu_pty_) {
        const short ev = static_cast<short>(POLLIN | (out_.empty() ? 0 : POLLOUT));
        fds.push_back({imu_pty_->master_fd(), ev, 0});
      }
      const size_t modbus_first = fds.size();
      if (modbus_) modbus_->append_pollfds(fds);
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        std::perror("sim_stand: poll");
        return 1;
      }
      if (fds[0].revents & POLLIN) {
        signalfd_siginfo si{};
        if (::read(signal_fd_, &si, sizeof si) > 0) {
          if (si.ssi_signo == SIGUSR1) {
            if (powered_) power_off();
            continue;  // the descriptors just listed are gone
          }
          stop_ = true;
        }
      }
      if (fds[1].revents & POLLIN) {
        uint64_t expirations = 0;
        if (::read(timer_fd_, &expirations, sizeof expirations) > 0) advance();
      }
      if (imu_pty_) {
        const pollfd& p = fds[2];
        if (p.revents & POLLIN) read_host();
        if (p.revents & POLLOUT) flush();
      }
      for (size_t i = modbus_first; i < fds.size() && modbus_; ++i) {
        if (fds[i].revents) modbus_->handle(fds[i]);
      }
    }
    report();
    return 0;
  }

 private:
  static Error sys(const std::string& what) { return Error{what + ": " + std::strerror(errno)}; }

  void advance() {
    const int64_t now = monotonic_now_ns();
    const double elapsed_s = static_cast<double>(now - t0_ns_) * 1e-9;
    if (opt_.duration_s > 0 && elapsed_s >= opt_.duration_s) stop_ = true;
    const auto due = static_cast<uint64_t>(std::floor(elapsed_s * sim_.imu_rate_hz));
    while (core_.imu().samples() < due) {
      const ImuSample s = core_.advance();
      const double t = core_.time_of(s);
      if (powered_) emit(s, t);
      if (modbus_) modbus_->tick(t);
    }
    flush();
  }

  void emit(const ImuSample& s, double t) {
    if (core_.stalled(t)) {
      ++stalled_samples_;
      return;
    }
    if (can_) {
      can_->send(core_.stream().socketcan_frames(s));
      return;
    }
    const bool slcan = stand_.imu.transport == config::ImuTransport::slcan;
    opened_once_ = opened_once_ || slcan_.open();
    // A closed adapter forwards nothing, except one with a backlog before it was ever opened:
    // its FIFO kept what the bus carried (buffers the host's tcflush cannot reach).
    const bool backlog = sim_.faults.backlog_s > 0;
    if (slcan && !slcan_.open() && !(backlog && !opened_once_)) return;
    const size_t cap = backlog ? std::max(kMaxQueuedBytes, backlog_bytes()) : kMaxQueuedBytes;
    if (out_.size() > cap) {
      ++overrun_samples_;
      return;
    }
    const size_t before = out_.size();
    if (slcan) {
      core_.stream().append_slcan(s, out_);
    } else {
      core_.stream().append_serial(s, out_);
    }
    bytes_per_sample_ = std::max(bytes_per_sample_, out_.size() - before);
  }

  size_t backlog_bytes() const {
    return static_cast<size_t>(sim_.faults.backlog_s * sim_.imu_rate_hz) *
           std::max<size_t>(bytes_per_sample_, 1);
  }

  void flush() {
    if (!imu_pty_ || out_.empty()) return;
    const ssize_t n = ::write(imu_pty_->master_fd(), out_.data(), out_.size());
    if (n > 0) out_.erase(0, static_cast<size_t>(n));
  }

  void read_host() {
    char buf[512];
    const ssize_t n = ::read(imu_pty_->master_fd(), buf, sizeof buf);
    if (n <= 0) return;
    if (stand_.imu.transport == config::ImuTransport::slcan) {
      // Replies go straight into the queue, between two samples' lines.
      slcan_.feed(buf, static_cast<size_t>(n), out_);
    }
  }

  void report() {
    keep_counters();
    modbus_.reset();
    const ModbusCounters& m = kept_;
    const StreamCounters& c = core_.stream().counters();
    std::fprintf(
        stderr,
        "sim_stand: stopped after %.3f s: %llu samples, %llu frames sent, %llu lost, "
        "%llu corrupted, %llu stalled, %llu overrun; modbus %llu requests, %llu "
        "replies, %llu swallowed, %llu exceptions, %llu refused, %llu connections, "
        "%llu dropped\n",
        core_.table().time_s(), static_cast<unsigned long long>(core_.imu().samples()),
        static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.lost),
        static_cast<unsigned long long>(c.corrupted),
        static_cast<unsigned long long>(stalled_samples_),
        static_cast<unsigned long long>(overrun_samples_),
        static_cast<unsigned long long>(m.requests), static_cast<unsigned long long>(m.replies),
        static_cast<unsigned long long>(m.timeouts), static_cast<unsigned long long>(m.exceptions),
        static_cast<unsigned long long>(m.refused), static_cast<unsigned long long>(m.connections),
        static_cast<unsigned long long>(m.dropped));
    const auto& ext = core_.table().extremes_deg();
    for (size_t i = 0; i < ext.size(); ++i)
      std::fprintf(stderr, "sim_stand: axis %s travelled %.3f..%.3f deg\n",
                   stand_.table.axes[i].name.c_str(), ext[i].first, ext[i].second);
  }

  const config::StandConfig& stand_;
  const SimConfig& sim_;
  RunOptions opt_;
  SimCore core_;
  SlcanCommands slcan_;
  std::unique_ptr<ModbusServer> modbus_;
  std::optional<Pty> table_pty_, imu_pty_;
  std::optional<SocketCanWriter> can_;
  int signal_fd_ = -1, timer_fd_ = -1;
  int64_t t0_ns_ = 0;
  std::string out_;
  uint64_t stalled_samples_ = 0, overrun_samples_ = 0;
  bool stop_ = false;
  bool powered_ = true;
  bool opened_once_ = false;
  size_t bytes_per_sample_ = 0;
  int off_port_ = 0;
  int64_t power_on_at_ns_ = 0;
  ModbusCounters kept_;
};

}  // namespace

int run_simulator(const config::StandConfig& stand, const SimConfig& sim, const RunOptions& opt) {
  std::unique_ptr<Simulator> s;
  try {
    s = std::make_unique<Simulator>(stand, sim, opt);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sim_stand: %s: %s\n", stand.source_path.c_str(), e.what());
    return 1;
  }
  Result<void> ok = s->setup();
  if (!ok) {
    std::fprintf(stderr, "sim_stand: %s\n", ok.error().message.c_str());
    return 1;
  }
  s->print_ready();
  return s->run();
}

}  // namespace calstand::sim
