#pragma once
// StanddBackend: the ApiBackend of standd (api_backend.hpp). Lives on the io_context thread:
// it owns the session index (SessionStore), the view of every session, the SSE subscribers,
// and the last table snapshot; it hands sessions to the TableWorker and receives their
// updates as posted SessionUpdate values (on_update, on the io_context thread).
//
// Status codes beyond the basic ones (docs/api.md has the full table): 404 unknown session or plan,
// 409 for an action the session's state does not allow (abort of a finished session, confirm
// when not waiting, resume of a session that is not interrupted, result before done),
// 503 when the index cannot be written.
// At startup recover() turns every session the index shows non-terminal into `interrupted`
// (or into its recorded outcome when record.json made it to disk), with `step` re-read from
// positions.csv; damaged files are listed, never fatal (session_recovery.hpp).
//
// The stand's condition (from the last table snapshot and the IMU stream) decides: while an
// axis holds a latched fault, POST /v1/sessions and …/resume answer 409 naming the axis and
// the fault; /v1/health answers 200 "ok" only when the stand is ready (table link up, no
// fault, interlocks closed, IMU streaming), else 503 "degraded" with the problems;
// POST /v1/stand/reset has the table thread write command.reset to every faulted axis (never
// automatic) and answers what cleared, with an audit line in the log. docs/api.md.
//
// Storage faults: POST /v1/sessions answers 507 while state_dir has less than min_free_mb
// free, and a refused POST leaves no directory and no row behind. A row or record.json the
// disk did not take is kept and retried every second and at destruction (pending_writes.hpp).

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/server/api_backend.hpp"
#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"
#include "daemon/imu_supervisor.hpp"
#include "daemon/lab_delivery.hpp"
#include "daemon/sample_buffer.hpp"
#include "daemon/session_control.hpp"
#include "daemon/table_worker.hpp"
#include "drivers/imu_source.hpp"
#include "session/plan_admission.hpp"
#include "storage/pending_writes.hpp"
#include "storage/session_store.hpp"

namespace calstand::http {
class PrometheusText;
}

namespace calstand::daemon {

class StanddBackend final : public ApiBackend {
 public:
  StanddBackend(boost::asio::io_context& io, const config::StandConfig& config,
                const calibration::StandChain& chain, SessionStore& store,
                std::string config_sha256);
  ~StanddBackend() override;  // a last try of the pending writes

  // Wiring, before the first request. `imu_link` (optional) reports the IMU's reopening.
  void attach(TableWorker* worker, const drivers::ImuSource* imu, const SampleBuffer* samples,
              const ImuSupervisor* imu_link = nullptr);
  void recover();
  // The lab database's sender (lab_delivery.hpp), when [lab] is configured: a session that
  // ends goes into the outbox with its row, and /v1/stand and /metrics show the delivery.
  void attach_lab(LabDelivery* lab) { lab_ = lab; }
  // The IMU counts as streaming while its last sample is younger than this (RunnerOptions).
  void set_imu_stall_s(double s) { imu_stall_s_ = s; }

  // Posted from the table thread.
  void on_update(const SessionUpdate& u);
  void on_table(const TableSnapshot& s) { table_ = s; }

  // For sd_notify STATUS= and READY=.
  std::function<void(const std::string&)> on_status;
  bool table_connected() const { return table_.connected; }
  bool busy() const;

  ApiReply health() override;
  ApiReply stand() override;
  ApiReply create_session(const nlohmann::json& body) override;
  ApiReply list_sessions() override;
  ApiReply get_session(const std::string& id) override;
  ApiReply session_action(const std::string& id, std::string_view action) override;
  ApiReply result(const std::string& id) override;
  ApiReply positions_csv(const std::string& id) override;
  ApiReply samples_npy(const std::string& id, int index) override;
  ApiReply metrics() override;
  ApiReply list_plans() override;
  ApiReply get_plan(const std::string& name) override;
  void stand_reset(const std::string& who, ReplyHandler done) override;
  std::shared_ptr<void> subscribe_events(const std::string& id,
                                         std::optional<std::uint64_t> after_id, EventSink sink,
                                         ApiReply& error) override;

 private:
  struct View {
    SessionRow row;
    double eta_s = 0.0;
    std::string prompt;
    nlohmann::json live;  // the last live estimate posted by the runner (null: none yet)
    std::string damaged;  // what recovery found wrong with its files (empty: nothing)
    std::shared_ptr<SessionControl> control;
    std::uint64_t last_event_id = 0;  // the id of its last event (events.jsonl, event_log.hpp)
  };
  struct Subscriber {
    std::string id;
    EventSink sink;
    bool alive = true;
    bool primed = false;  // has had its first events (state or replay); live ones follow
  };
  nlohmann::json view_json(const View& v) const;
  ApiReply start(View& v, SessionJob job);
  // The job for session `v`: its identity, this station and config, the steps to run.
  SessionJob job_for(const View& v, StepProgram program, calibration::Positions finished,
                     SessionDir dir) const;
  // The first latched fault, as a 409 message; nullopt when no axis holds one.
  std::optional<std::string> held_fault() const;
  std::vector<std::string> stand_problems() const;
  bool imu_streaming() const;
  void add_table_metrics(http::PrometheusText& m) const;
  nlohmann::json lab_json() const;  // null without [lab]
  int64_t lab_outbox_depth() const;
  TravelStart travel_start(int first_step) const;
  // The request's "plan" (a name or an inline object) admitted against the stand.
  Admission admit(const nlohmann::json& plan) const;
  // Gives the event the session's next id, appends it to its events.jsonl, sends it.
  void emit(const std::string& id, const std::string& event, const nlohmann::json& data);
  // A new subscriber's first events: the state now, or the logged ones after `after_id`.
  bool prime(Subscriber& s, const View& v, std::optional<std::uint64_t> after_id);
  std::string event_log_path(const std::string& id) const;
  Result<void> save(const View& v);
  void keep_file(const std::string& path, std::string bytes);  // written now or retried
  void retry_pending();
  std::optional<ApiReply> refuse_on_low_space() const;
  ApiReply storage_refusal(const std::string& message) const;  // 507 on a full disk, else 503
  void forget(const std::string& id);  // a refused POST: no row, no directory, no view

  boost::asio::io_context& io_;
  const config::StandConfig& config_;
  const calibration::StandChain& chain_;
  SessionStore& store_;
  std::string config_sha256_;
  TableWorker* worker_ = nullptr;
  const drivers::ImuSource* imu_ = nullptr;
  const SampleBuffer* samples_ = nullptr;
  const ImuSupervisor* imu_link_ = nullptr;
  LabDelivery* lab_ = nullptr;
  double imu_stall_s_ = 2.0;
  std::map<std::string, View> sessions_;
  std::list<std::shared_ptr<Subscriber>> subscribers_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  TableSnapshot table_;
  PendingWrites pending_;
  boost::asio::steady_timer retry_timer_;
  bool retry_armed_ = false;
  uint64_t steps_total_ = 0;
  uint64_t sessions_created_ = 0;
};

std::string new_session_id();

}  // namespace calstand::daemon
