#pragma once
// LabDelivery: the thread that sends the lab outbox (storage/outbox.hpp) to the lab database
// (docs/lab-database.md).
//
// Why a thread of its own: libpq waits for a network and a server; neither the io_context
// (HTTP, IMU) nor the table thread may ever wait for them. This thread owns its libpq
// connection and its own SQLite connection to standd.db and shares only status() (one mutex)
// and wake() with the io thread. Every libpq wait is bounded (lab/pg_connection.hpp) and ends
// at once when stop() signals its eventfd, so standd's exit never waits for a database.
//
// The loop: take the oldest message; connect (and migrate the schema, lab/lab_schema.hpp) if
// there is no usable connection; upsert it (lab/session_upsert.hpp); remove it from the outbox
// only after the COMMIT came back. A failure keeps the message (a refusal of the upsert also
// counts against the message, outbox.hpp) and waits 1 s, 2 s, 4 s … at most 30 s before the
// next try, so that a database that is back is used within 30 s; the first success resets
// the wait. With nothing to send it
// sleeps until wake() (a session ended) or 10 s pass. A restart simply finds the outbox again.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "common/result.hpp"
#include "config/lab_config.hpp"
#include "storage/outbox.hpp"

namespace calstand::http {
class PrometheusText;
}
namespace calstand::lab {
class PgConnection;
}

namespace calstand::daemon {

struct LabStatus {
  bool connected = false;
  int64_t delivered = 0;       // messages committed by the database since start
  int64_t failures = 0;        // failed attempts since start
  std::string last_error;      // of the latest attempt; "" once one succeeded
  std::string last_error_utc;  // when it happened (ISO 8601), "" when none
  std::string last_delivery_utc;
  double retry_in_s = 0.0;  // while waiting after a failure
};

class LabDelivery {
 public:
  // `db_path`: state_dir/standd.db, already created by SessionStore::open.
  LabDelivery(config::LabConfig config, std::string db_path);
  ~LabDelivery();  // stop()
  LabDelivery(const LabDelivery&) = delete;
  LabDelivery& operator=(const LabDelivery&) = delete;

  void start();
  void wake();  // a message was put into the outbox
  void stop();  // ends every wait at once and joins the thread

  LabStatus status() const;

 private:
  void run();
  // Connects (lab.password_file read now) and brings the schema up to date.
  Result<lab::PgConnection> connect() const;
  // One message: a connection if there is none, the upsert, the outbox's remove.
  Result<void> deliver(Outbox& outbox, std::optional<lab::PgConnection>& db,
                       const OutboxMessage& m) const;
  bool sleep_for_s(double s);  // false when stopped
  void failed(const std::string& error, double retry_in_s);
  void delivered();
  std::string password() const;  // lab.password_file re-read at each connect

  config::LabConfig config_;
  std::string db_path_;
  int stop_fd_ = -1;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool woken_ = false;
  LabStatus status_;
};

// standd_lab_* of GET /metrics (docs/api.md).
void add_lab_metrics(http::PrometheusText& m, const LabStatus& s, int64_t outbox_depth);

// The "lab" object of GET /v1/stand (docs/api.md); `outbox_depth` counted by the caller.
nlohmann::json lab_status_json(const config::LabConfig& config, const LabStatus& s,
                               int64_t outbox_depth);

}  // namespace calstand::daemon
