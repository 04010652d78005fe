#pragma once
// systemd integration through libsystemd's sd_notify (a no-op without NOTIFY_SOCKET):
// READY=1 once config, table and IMU are up; STATUS= with the session's progress;
// WATCHDOG=1 from a timer on the io_context at half of WatchdogSec (sd_watchdog_enabled), so a
// blocked event loop stops the pings and systemd restarts the service; STOPPING=1 on the way out.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <string>

namespace calstand::daemon {

class SystemdNotifier {
 public:
  explicit SystemdNotifier(boost::asio::io_context& io) : timer_(io) {}
  void ready();
  void status(const std::string& text);
  void stopping();
  // Starts the WATCHDOG=1 timer when systemd asked for one; returns the period in µs (0: none).
  uint64_t start_watchdog();
  void stop_watchdog() { timer_.cancel(); }
  bool ready_sent() const { return ready_sent_; }

 private:
  void arm();
  boost::asio::steady_timer timer_;
  uint64_t period_us_ = 0;
  bool ready_sent_ = false;
};

}  // namespace calstand::daemon
