#include "daemon/table_worker.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "daemon/clock.hpp"

namespace calstand::daemon {

namespace {
constexpr int64_t kReconnectPeriod_ns = 1'000'000'000;
constexpr int64_t kIdleReadPeriod_ns = 250'000'000;
}  // namespace

TableWorker::TableWorker(const config::StandConfig& config, const calibration::StandChain& chain,
                         std::unique_ptr<drivers::TableDriver> driver, SampleBuffer& samples,
                         OnUpdate on_update, OnTable on_table, RunnerOptions options)
    : config_(config),
      chain_(chain),
      driver_(std::move(driver)),
      samples_(samples),
      on_update_(std::move(on_update)),
      on_table_(std::move(on_table)),
      options_(options),
      heartbeat_(config.table, *driver_) {}

TableWorker::~TableWorker() {
  request_shutdown();
  join();
}

void TableWorker::start() {
  heartbeat_.start();
  thread_ = std::thread([this] { loop(); });
}

bool TableWorker::submit(SessionJob job, std::shared_ptr<SessionControl> control) {
  std::lock_guard lock(mutex_);
  if (busy_ || pending_ || pending_reset_ || stop_) return false;
  pending_ = std::move(job);
  pending_control_ = std::move(control);
  cv_.notify_all();
  return true;
}

bool TableWorker::submit_reset(OnReset done) {
  std::lock_guard lock(mutex_);
  if (busy_ || pending_ || pending_reset_ || stop_) return false;
  pending_reset_ = std::move(done);
  cv_.notify_all();
  return true;
}

// A deliberate act (never automatic): command.reset to every faulted axis, then read until
// the faults clear or 2 s pass.
ResetReport TableWorker::run_reset() {
  ResetReport report;
  if (!driver_->connected()) {
    if (auto ok = driver_->connect(); !ok) {
      report.error = "table link down: " + ok.error().message;
      return report;
    }
  }
  auto before = driver_->read_state();
  if (!before) {
    report.error = "table: " + before.error().message;
    return report;
  }
  for (size_t i = 0; i < config_.table.axes.size() && i < before->axes.size(); ++i) {
    AxisReset r;
    r.axis = config_.table.axes[i].name;
    r.fault_before = r.fault_after = before->axes[i].fault;
    r.watchdog_before = before->axes[i].watchdog;
    if (r.fault_before) {
      if (!config_.table.axes[i].command.reset) {
        r.error = "no command.reset value configured: clear it at the drive";
      } else if (auto ok = driver_->reset_axis(static_cast<int>(i)); !ok) {
        r.error = ok.error().message;
      } else {
        r.reset_written = true;
      }
    }
    report.axes.push_back(r);
  }
  const int64_t deadline = monotonic_now_ns() + 2'000'000'000;
  for (;;) {
    auto after = driver_->read_state();
    bool pending = false;
    if (after) {
      snapshot_.state = *after;
      snapshot_.connected = true;
      for (size_t i = 0; i < report.axes.size() && i < after->axes.size(); ++i) {
        report.axes[i].fault_after = after->axes[i].fault;
        pending = pending || (report.axes[i].reset_written && after->axes[i].fault);
      }
    }
    if (!pending || monotonic_now_ns() > deadline) break;
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::max(10, config_.table.poll_interval_ms)));
  }
  snapshot_.modbus_errors = driver_->error_count();
  on_table_(snapshot_);
  return report;
}

void TableWorker::request_shutdown() {
  std::lock_guard lock(mutex_);
  stop_ = true;
  if (running_control_) running_control_->interrupt = true;
  if (pending_control_) pending_control_->interrupt = true;
  cv_.notify_all();
}

void TableWorker::release_session() {
  std::lock_guard lock(mutex_);
  running_control_.reset();
  busy_ = false;
}

void TableWorker::join() {
  if (thread_.joinable()) thread_.join();
}

void TableWorker::idle_tick(int64_t now) {
  if (!driver_->connected()) {
    if (now - last_connect_try_ns_ < kReconnectPeriod_ns) return;
    last_connect_try_ns_ = now;
    if (auto ok = driver_->connect(); !ok) {
      if (snapshot_.error != ok.error().message)
        spdlog::warn("table {}: {}", driver_->describe(), ok.error().message);
      snapshot_.connected = false;
      snapshot_.error = ok.error().message;
      snapshot_.modbus_errors = driver_->error_count();
      on_table_(snapshot_);
      return;
    }
    spdlog::info("table {}: connected", driver_->describe());
    read_errors_ = 0;
  }
  if (now - last_read_ns_ < kIdleReadPeriod_ns) return;
  last_read_ns_ = now;
  auto state = driver_->read_state();
  snapshot_.modbus_errors = driver_->error_count();
  if (state) {
    read_errors_ = 0;
    snapshot_.connected = true;
    snapshot_.error.clear();
    snapshot_.state = *state;
  } else if (++read_errors_ >= options_.max_consecutive_read_errors) {
    spdlog::error("table {}: link lost: {}", driver_->describe(), state.error().message);
    driver_->disconnect();
    snapshot_.connected = false;
    snapshot_.error = state.error().message;
  }
  on_table_(snapshot_);
}

void TableWorker::loop() {
  while (!stop_) {
    std::optional<SessionJob> job;
    std::shared_ptr<SessionControl> control;
    OnReset reset;
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(std::max(10, config_.table.poll_interval_ms)),
                   [this] { return stop_ || pending_.has_value() || pending_reset_; });
      if (stop_) break;
      if (pending_reset_ && !pending_) {
        reset = std::move(pending_reset_);
        pending_reset_ = nullptr;
        busy_ = true;
      } else if (pending_) {
        job = std::move(pending_);
        pending_.reset();
        control = std::move(pending_control_);
        running_control_ = control;
        busy_ = true;
      }
    }
    if (reset) {
      const ResetReport report = run_reset();
      {
        std::lock_guard lock(mutex_);
        busy_ = false;
      }
      reset(report);
      continue;
    }
    if (job) {
      run_session(std::move(*job), *control);
      continue;
    }
    idle_tick(monotonic_now_ns());
  }
  shut_down();
}

void TableWorker::run_session(SessionJob job, SessionControl& control) {
  SessionRunner session(
      config_, chain_, *driver_, samples_, control,
      [this](const SessionUpdate& u) {
        // The stand is free before its end is told: a POST right after the SSE `end`
        // must not find it busy.
        if (is_terminal(u.state)) release_session();
        on_update_(u);
      },
      [this](const TableSnapshot& s) {
        snapshot_ = s;
        on_table_(s);
      },
      options_, &heartbeat_);
  session.run(std::move(job));
  release_session();
}

void TableWorker::shut_down() {
  // A pending job never started: report it interrupted so the index stays truthful.
  std::optional<SessionJob> left;
  OnReset left_reset;
  {
    std::lock_guard lock(mutex_);
    left = std::move(pending_);
    pending_.reset();
    left_reset = std::move(pending_reset_);
    pending_reset_ = nullptr;
  }
  if (left_reset) left_reset(ResetReport{"standd is stopping", {}});
  if (left) {
    SessionUpdate u = session_update(*left, SessionState::interrupted);
    u.error = "standd stopped before the session started";
    on_update_(u);
  }
  heartbeat_.stop();  // before the last commands: it would reconnect a link closed below
  if (driver_->connected()) {
    if (auto ok = driver_->stop_all(); !ok)
      spdlog::error("table stop at shutdown: {}", ok.error().message);
    driver_->disconnect();
  }
  finished_ = true;
}

}  // namespace calstand::daemon
