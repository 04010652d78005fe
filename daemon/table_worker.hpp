#pragma once
// TableWorker: the one thread that owns the TableDriver (libmodbus contexts are not
// thread-safe, and every call blocks for up to timeout_ms · (retries + 1)).
//
// Idle, it keeps the link up (reconnecting once a second) and reads the table every
// idle_read_ms for GET /v1/stand. Given a session, it runs it with a SessionRunner and goes
// back to idle. Given a reset (POST /v1/stand/reset) while idle, it writes command.reset to
// every axis that holds a fault, reads the axes until the faults clear (at most 2 s) and
// reports what cleared. The heartbeat runs on its own thread (HeartbeatKeeper) from start()
// until the thread's last stop command. shutdown() interrupts a running session, stops the
// table, and ends the thread.
// Everything it tells the io_context side goes out through the two callbacks, which the
// caller makes thread-safe (standd posts them to the io_context).

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"
#include "daemon/heartbeat_keeper.hpp"
#include "daemon/sample_buffer.hpp"
#include "daemon/session_control.hpp"
#include "daemon/session_runner.hpp"
#include "drivers/table_driver.hpp"

namespace calstand::daemon {

// What a reset did, axis by axis.
struct AxisReset {
  std::string axis;
  bool fault_before = false;
  bool watchdog_before = false;
  bool reset_written = false;
  bool fault_after = false;
  std::string error;  // why it was not reset, or the write's error
};
struct ResetReport {
  std::string error;  // the reset could not run at all (busy, link down)
  std::vector<AxisReset> axes;
};

class TableWorker {
 public:
  using OnUpdate = std::function<void(const SessionUpdate&)>;
  using OnTable = std::function<void(const TableSnapshot&)>;
  using OnReset = std::function<void(const ResetReport&)>;

  TableWorker(const config::StandConfig& config, const calibration::StandChain& chain,
              std::unique_ptr<drivers::TableDriver> driver, SampleBuffer& samples,
              OnUpdate on_update, OnTable on_table, RunnerOptions options = {});
  ~TableWorker();  // shutdown() and join
  TableWorker(const TableWorker&) = delete;
  TableWorker& operator=(const TableWorker&) = delete;

  void start();
  // false when a session is already queued or running.
  bool submit(SessionJob job, std::shared_ptr<SessionControl> control);
  // Runs a reset on the table thread when idle; `done` is called from that thread (the
  // caller posts it on). false when a session or another reset is queued or running.
  bool submit_reset(OnReset done);
  // Interrupts the session, stops the table, ends the thread. Returns at once; finished()
  // says when the thread is done, join() waits.
  void request_shutdown();
  bool finished() const { return finished_; }
  void join();

 private:
  void loop();
  void run_session(SessionJob job, SessionControl& control);
  // After the loop: what was pending is told it will not run, the table stops and disconnects.
  void shut_down();
  void idle_tick(int64_t now_ns);
  ResetReport run_reset();
  void release_session();  // the session is over: submit() may take the next

  const config::StandConfig& config_;
  const calibration::StandChain& chain_;
  std::unique_ptr<drivers::TableDriver> driver_;
  SampleBuffer& samples_;
  OnUpdate on_update_;
  OnTable on_table_;
  RunnerOptions options_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<SessionJob> pending_;
  std::shared_ptr<SessionControl> pending_control_;
  std::shared_ptr<SessionControl> running_control_;
  OnReset pending_reset_;
  bool busy_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::thread thread_;

  int64_t last_connect_try_ns_ = 0, last_read_ns_ = 0;
  int read_errors_ = 0;
  TableSnapshot snapshot_;
  HeartbeatKeeper heartbeat_;
};

}  // namespace calstand::daemon
