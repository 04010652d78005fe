#pragma once
// HeartbeatKeeper: the heartbeat's own thread. The drive's communication watchdog faults the
// table when its heartbeat counter stops changing; the counter therefore must not wait for
// the command path (a move's retries, a slow read, a session's settle loop). This thread calls
// TableDriver::service_heartbeat every period/4 (the driver writes when a period is due, and
// lets the write in between two attempts of a retried command) from start() to stop().
//
// It also watches what the drive's watchdog sees: the time since the last heartbeat the drive
// accepted. watchdog_gap_s() tells the session engine, when a fault appears, whether the
// heartbeat had been missing longer than [table.heartbeat] watchdog_ms — so that a failure
// caused by the drive's watchdog says so.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>

#include "config/stand_config.hpp"
#include "drivers/table_driver.hpp"

namespace calstand::daemon {

class HeartbeatKeeper {
 public:
  HeartbeatKeeper(const config::TableConfig& table, drivers::TableDriver& driver)
      : table_(table), driver_(driver) {}
  ~HeartbeatKeeper() { stop(); }
  HeartbeatKeeper(const HeartbeatKeeper&) = delete;
  HeartbeatKeeper& operator=(const HeartbeatKeeper&) = delete;

  void start();  // no thread without [table.heartbeat]
  void stop();

  // The longest time without an accepted heartbeat that ended (or is still running) within
  // the last `within_s`, if it exceeded watchdog_ms; nullopt otherwise or without heartbeat.
  std::optional<double> watchdog_gap_s(int64_t now_ns, double within_s) const;

 private:
  void loop();
  void observe(int64_t now_ns);

  const config::TableConfig& table_;
  drivers::TableDriver& driver_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  int64_t started_ns_ = 0;
  std::atomic<int64_t> overdue_at_ns_{0};  // when a gap beyond watchdog_ms was last seen
  std::atomic<int64_t> overdue_gap_ns_{0};
};

}  // namespace calstand::daemon
