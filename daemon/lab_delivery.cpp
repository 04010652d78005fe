#include "daemon/lab_delivery.hpp"

#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>

#include "api/server/prometheus.hpp"
#include "common/token_file.hpp"
#include "daemon/clock.hpp"
#include "lab/lab_schema.hpp"
#include "lab/pg_connection.hpp"
#include "lab/session_upsert.hpp"
#include "storage/outbox.hpp"

namespace calstand::daemon {

namespace {
constexpr double kFirstRetryS = 1.0;
constexpr double kMaxRetryS = 30.0;
constexpr double kIdlePollS = 10.0;  // a message put without wake() (none known) waits this
}  // namespace

LabDelivery::LabDelivery(config::LabConfig config, std::string db_path)
    : config_(std::move(config)), db_path_(std::move(db_path)) {
  stop_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
}

LabDelivery::~LabDelivery() {
  stop();
  if (stop_fd_ >= 0) ::close(stop_fd_);
}

void LabDelivery::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
}

void LabDelivery::wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  cv_.notify_all();
}

void LabDelivery::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (stop_fd_ >= 0) {
    const uint64_t one = 1;
    (void)!::write(stop_fd_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
}

LabStatus LabDelivery::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

bool LabDelivery::sleep_for_s(double s) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, std::chrono::duration<double>(s), [this] { return stopping_; });
  return !stopping_;
}

void LabDelivery::failed(const std::string& error, double retry_in_s) {
  std::lock_guard lock(mutex_);
  // One line per change of error, not per attempt: a database down for a day must not fill
  // the journal.
  if (error != status_.last_error)
    spdlog::warn("lab database: {} (kept in the outbox, next try in {:.0f} s)", error, retry_in_s);
  status_.last_error = error;
  status_.last_error_utc = utc_now_iso();
  status_.retry_in_s = retry_in_s;
  ++status_.failures;
}

void LabDelivery::delivered() {
  std::lock_guard lock(mutex_);
  if (!status_.last_error.empty()) spdlog::info("lab database: delivering again");
  status_.last_error.clear();
  status_.retry_in_s = 0.0;
  status_.last_delivery_utc = utc_now_iso();
  ++status_.delivered;
}

std::string LabDelivery::password() const {
  if (config_.password_file.empty()) return "";
  auto t = read_token_file(config_.password_file, /*strict=*/true);
  return t ? t->token : "";
}

Result<lab::PgConnection> LabDelivery::connect() const {
  if (!config_.password_file.empty())
    if (auto t = read_token_file(config_.password_file, /*strict=*/true); !t)
      return Error{"lab.password_file: " + t.error().message};
  lab::PgOptions options{config_.database,
                         password(),
                         static_cast<int>(config_.connect_timeout_s),
                         static_cast<int>(config_.statement_timeout_ms),
                         "standd",
                         stop_fd_};
  auto c = lab::PgConnection::connect(options);
  if (!c) return c;
  auto version = lab::migrate(*c);
  if (!version) return version.error();
  spdlog::info("lab database: connected, schema version {}", *version);
  return c;
}

Result<void> LabDelivery::deliver(Outbox& outbox, std::optional<lab::PgConnection>& db,
                                  const OutboxMessage& m) const {
  if (db && !db->ok()) db.reset();
  if (!db) {
    auto c = connect();
    if (!c) return c.error();
    db.emplace(std::move(*c));
  }
  if (auto ok = lab::upsert_session(*db, m.payload); !ok) {
    // A server that went away makes every later statement fail too: connect afresh.
    db.reset();
    (void)outbox.note_failure(m.seq, ok.error().message);
    return Error{"session " + m.session_id + ": " + ok.error().message};
  }
  // Committed: from here on a crash before the remove only sends it once more, and the
  // upsert by id makes that harmless.
  return outbox.remove(m.seq);
}

void LabDelivery::run() {
  std::optional<Outbox> outbox;
  std::optional<lab::PgConnection> db;
  double retry_s = kFirstRetryS;
  // Waits after a failure; false when stopped.
  auto back_off = [&](const std::string& error) {
    failed(error, retry_s);
    const double wait_s = retry_s;
    retry_s = std::min(2.0 * retry_s, kMaxRetryS);
    return sleep_for_s(wait_s);
  };
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      woken_ = false;
      status_.connected = db && db->ok();
    }
    if (!outbox) {
      auto o = Outbox::open(db_path_);
      if (!o) {
        if (!back_off(o.error().message)) return;
        continue;
      }
      outbox.emplace(std::move(*o));
    }
    auto next = outbox->oldest();
    if (!next) {
      if (!back_off(next.error().message)) return;
      continue;
    }
    if (!*next) {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::duration<double>(kIdlePollS),
                   [this] { return stopping_ || woken_; });
      continue;
    }
    if (auto ok = deliver(*outbox, db, **next); !ok) {
      if (!back_off(ok.error().message)) return;
      continue;
    }
    spdlog::info("lab database: session {} delivered", (*next)->session_id);
    delivered();
    retry_s = kFirstRetryS;
  }
}

nlohmann::json lab_status_json(const config::LabConfig& config, const LabStatus& s,
                               int64_t outbox_depth) {
  auto or_null = [](const std::string& v) {
    return v.empty() ? nlohmann::json() : nlohmann::json(v);
  };
  return {{"database", config.database},
          {"connected", s.connected},
          {"outbox_depth", outbox_depth},
          {"delivered", s.delivered},
          {"failures", s.failures},
          {"last_error", or_null(s.last_error)},
          {"last_error_utc", or_null(s.last_error_utc)},
          {"last_delivery_utc", or_null(s.last_delivery_utc)},
          {"retry_in_s", s.retry_in_s}};
}

void add_lab_metrics(http::PrometheusText& m, const LabStatus& s, int64_t outbox_depth) {
  m.family("standd_lab_outbox_depth", "gauge",
           "Finished sessions waiting to be sent to the lab database.");
  m.sample("standd_lab_outbox_depth", static_cast<double>(outbox_depth));
  m.family("standd_lab_connected", "gauge", "1 while standd holds a lab database connection.");
  m.sample("standd_lab_connected", s.connected ? 1 : 0);
  m.family("standd_lab_delivered_total", "counter", "Sessions the lab database committed.");
  m.sample("standd_lab_delivered_total", static_cast<double>(s.delivered));
  m.family("standd_lab_failures_total", "counter", "Failed attempts to send to the lab database.");
  m.sample("standd_lab_failures_total", static_cast<double>(s.failures));
  // The text of the error as a label, present only while the latest attempt failed: one
  // series at a time, so alerting can show it without a log search.
  m.family("standd_lab_last_error", "gauge",
           "1 while the latest attempt to send failed; the error is the label.");
  if (!s.last_error.empty()) m.sample("standd_lab_last_error", 1, {{"error", s.last_error}});
}

}  // namespace calstand::daemon
