#pragma once
// TableWorker: the one thread that owns the TableDriver (libmodbus contexts are not
// thread-safe, and every call blocks for up to timeout_ms · (retries + 1)).
//
// Idle, it keeps the link up (reconnecting once a second), services the heartbeat and reads
// the table every idle_read_ms for GET /v1/stand. Given a session, it runs it with a
// SessionRunner (which services the heartbeat itself) and goes back to idle. shutdown()
// interrupts a running session, stops the table, and ends the thread.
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
#include "daemon/sample_buffer.hpp"
#include "daemon/session_control.hpp"
#include "daemon/session_runner.hpp"
#include "drivers/table_driver.hpp"

namespace calstand::daemon {

class TableWorker {
 public:
  using OnUpdate = std::function<void(const SessionUpdate&)>;
  using OnTable = std::function<void(const TableSnapshot&)>;

  TableWorker(const config::StandConfig& config, const calibration::StandChain& chain,
              std::unique_ptr<drivers::TableDriver> driver, SampleBuffer& samples,
              OnUpdate on_update, OnTable on_table, RunnerOptions options = {});
  ~TableWorker();  // shutdown() and join
  TableWorker(const TableWorker&) = delete;
  TableWorker& operator=(const TableWorker&) = delete;

  void start();
  // false when a session is already queued or running.
  bool submit(SessionJob job, std::shared_ptr<SessionControl> control);
  // Interrupts the session, stops the table, ends the thread. Returns at once; finished()
  // says when the thread is done, join() waits.
  void request_shutdown();
  bool finished() const { return finished_; }
  void join();

 private:
  void loop();
  void idle_tick(int64_t now_ns);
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
  bool busy_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::thread thread_;

  int64_t last_connect_try_ns_ = 0, last_read_ns_ = 0;
  int read_errors_ = 0;
  TableSnapshot snapshot_;
};

}  // namespace calstand::daemon
