#include "daemon/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>

namespace calstand::daemon {

void SystemdNotifier::ready() {
  if (ready_sent_) return;
  ready_sent_ = true;
  sd_notify(0, "READY=1\nSTATUS=ready, idle");
}

void SystemdNotifier::status(const std::string& text) { sd_notify(0, ("STATUS=" + text).c_str()); }

void SystemdNotifier::stopping() { sd_notify(0, "STOPPING=1\nSTATUS=stopping"); }

uint64_t SystemdNotifier::start_watchdog() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return 0;
  period_us_ = usec / 2;
  sd_notify(0, "WATCHDOG=1");
  arm();
  return period_us_;
}

void SystemdNotifier::arm() {
  timer_.expires_after(std::chrono::microseconds(period_us_));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec) return;  // operation_aborted: stopping
    sd_notify(0, "WATCHDOG=1");
    arm();
  });
}

}  // namespace calstand::daemon
