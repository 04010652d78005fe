#include "daemon/heartbeat_keeper.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "daemon/clock.hpp"

namespace calstand::daemon {

void HeartbeatKeeper::start() {
  if (!table_.heartbeat || thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = false;
  }
  started_ns_ = monotonic_now_ns();
  thread_ = std::thread([this] { loop(); });
}

void HeartbeatKeeper::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void HeartbeatKeeper::observe(int64_t now_ns) {
  const int64_t last = driver_.last_heartbeat_ok_ns();
  const int64_t since = std::max(last, started_ns_);
  const int64_t gap = now_ns - since;
  if (gap > int64_t{table_.heartbeat->watchdog_ms} * 1'000'000) {
    if (overdue_at_ns_ == 0 || now_ns - overdue_at_ns_ > 1'000'000'000)
      spdlog::warn(
          "table heartbeat: none accepted for {:.1f} s, beyond the drive's watchdog ({} ms)",
          static_cast<double>(gap) * 1e-9, table_.heartbeat->watchdog_ms);
    overdue_at_ns_ = now_ns;
    overdue_gap_ns_ = gap;
  }
}

void HeartbeatKeeper::loop() {
  const auto tick = std::chrono::milliseconds(std::max(5, table_.heartbeat->period_ms / 4));
  std::string last_error;
  std::unique_lock lock(mutex_);
  while (!stop_) {
    lock.unlock();
    const int64_t now = monotonic_now_ns();
    if (driver_.connected()) {
      const int64_t accepted = driver_.last_heartbeat_ok_ns();
      auto ok = driver_.service_heartbeat(now);
      if (!ok) {
        // Once per kind of failure, until a heartbeat gets through again.
        if (ok.error().message != last_error)
          spdlog::warn("table heartbeat: {}", ok.error().message);
        last_error = ok.error().message;
      } else if (driver_.last_heartbeat_ok_ns() != accepted && !last_error.empty()) {
        spdlog::info("table heartbeat: accepted again");
        last_error.clear();
      }
      observe(monotonic_now_ns());
    } else {
      started_ns_ = now;  // no link, no watchdog to feed: the gap counts from the reconnect
    }
    lock.lock();
    cv_.wait_for(lock, tick, [this] { return stop_; });
  }
}

std::optional<double> HeartbeatKeeper::watchdog_gap_s(int64_t now_ns, double within_s) const {
  if (!table_.heartbeat) return std::nullopt;
  const int64_t at = overdue_at_ns_;
  if (at == 0 || static_cast<double>(now_ns - at) * 1e-9 > within_s) return std::nullopt;
  return static_cast<double>(overdue_gap_ns_) * 1e-9;
}

}  // namespace calstand::daemon
