#include "daemon/standd_backend.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <sstream>

#include "api/server/json_body.hpp"
#include "api/server/prometheus.hpp"
#include "common/durable_file.hpp"
#include "daemon/clock.hpp"
#include "daemon/session_runner.hpp"
#include "session/plan_admission.hpp"
#include "session/plan_summary.hpp"
#include "session/session_result.hpp"
#include "storage/event_log.hpp"
#include "storage/free_space.hpp"
#include "storage/lab_message.hpp"
#include "storage/plan_files.hpp"
#include "storage/session_dir.hpp"
#include "storage/session_recovery.hpp"

namespace calstand::daemon {

std::string new_session_id() {
  // Sortable by creation time, unique enough for one stand: UTC second plus 32 random bits.
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[48];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  static std::mt19937 rng{std::random_device{}()};
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "-%08x", static_cast<unsigned>(rng()));
  return std::string(buf) + suffix;
}

StanddBackend::StanddBackend(boost::asio::io_context& io, const config::StandConfig& config,
                             const calibration::StandChain& chain, SessionStore& store,
                             std::string config_sha256)
    : io_(io),
      config_(config),
      chain_(chain),
      store_(store),
      config_sha256_(std::move(config_sha256)),
      retry_timer_(io) {}

StanddBackend::~StanddBackend() {
  if (pending_.empty()) return;
  if (auto ok = pending_.retry(store_); !ok)
    spdlog::error("standd stops with {} writes the disk did not take: {}", pending_.size(),
                  ok.error().message);
}

void StanddBackend::attach(TableWorker* worker, const drivers::ImuSource* imu,
                           const SampleBuffer* samples, const ImuSupervisor* imu_link) {
  worker_ = worker;
  imu_ = imu;
  samples_ = samples;
  imu_link_ = imu_link;
}

Result<void> StanddBackend::save(const View& v) {
  // A finished session and its lab outbox message are one write (storage/outbox.hpp).
  std::optional<std::string> message;
  if (lab_ && goes_to_lab(v.row.state))
    message = lab_message(v.row, SessionDir::path_for(config_.daemon.state_dir, v.row.id),
                          {config_.daemon.station, config_sha256_, software_version()})
                  .dump();
  auto ok = message ? store_.upsert(v.row, *message) : store_.upsert(v.row);
  if (ok) {
    pending_.row_written(v.row.id);
    if (message) lab_->wake();
    return ok;
  }
  spdlog::error("{} (kept, written when the disk allows)", ok.error().message);
  pending_.row(v.row, std::move(message));
  retry_pending();
  return ok;
}

void StanddBackend::keep_file(const std::string& path, std::string bytes) {
  if (auto ok = write_file_durably(path, bytes); ok) return;
  pending_.file(path, std::move(bytes));
  retry_pending();
}

// Arms the once-a-second retry while anything is pending (the first call only arms).
void StanddBackend::retry_pending() {
  if (retry_armed_ || pending_.empty()) return;
  retry_armed_ = true;
  retry_timer_.expires_after(std::chrono::seconds(1));
  retry_timer_.async_wait(
      [this, alive = std::weak_ptr<bool>(alive_)](const boost::system::error_code& ec) {
        if (ec || alive.expired()) return;
        retry_armed_ = false;
        const std::size_t before = pending_.size();
        (void)pending_.retry(store_);
        if (lab_ && pending_.size() < before) lab_->wake();
        if (pending_.size() < before)
          spdlog::info("storage: {} pending writes done, {} left", before - pending_.size(),
                       pending_.size());
        retry_pending();
      });
}

void StanddBackend::recover() {
  auto rows = store_.list();
  if (!rows) {
    spdlog::error("{}", rows.error().message);
    return;
  }
  for (auto& row : *rows) {
    RecoveredSession r = recover_session(row, config_.daemon.state_dir);
    View v;
    v.row = std::move(r.row);
    v.damaged = std::move(r.damaged);
    if (!v.damaged.empty()) spdlog::error("session {}: damaged: {}", row.id, v.damaged);
    // The ids go on from the last one on disk, so that a client's Last-Event-ID still means
    // the same event after this restart.
    const std::string log_path = event_log_path(row.id);
    if (auto log = read_event_log(log_path, UINT64_MAX); log) {
      v.last_event_id = log->last_id;
      if (log->torn) {
        spdlog::warn("session {}: {} ends in a torn line, cut off", row.id, log_path);
        if (auto ok = truncate_torn_tail(log_path, *log); !ok)
          spdlog::error("{}", ok.error().message);
      }
    } else {
      spdlog::error("session {}: {}", row.id, log.error().message);
    }
    const std::string id = row.id;
    const bool changed = r.changed;
    if (changed) {
      spdlog::warn("session {}: found {} at startup, now {} with {} finished steps", row.id,
                   to_string(row.state), to_string(v.row.state), v.row.step);
      (void)save(v);
    }
    View& stored = sessions_[id] = std::move(v);
    if (changed) {  // what a client that reconnects after the restart must hear
      emit(id, "state", view_json(stored));
      if (is_terminal(stored.row.state)) emit(id, "end", view_json(stored));
    }
  }
}

std::string StanddBackend::event_log_path(const std::string& id) const {
  return SessionDir::path_for(config_.daemon.state_dir, id) + "/" + kEventLogName;
}

bool StanddBackend::busy() const {
  for (const auto& [id, v] : sessions_)
    if (!is_terminal(v.row.state)) return true;
  return false;
}

nlohmann::json StanddBackend::view_json(const View& v) const {
  nlohmann::json j = {{"id", v.row.id},
                      {"state", to_string(v.row.state)},
                      {"step", v.row.step},
                      {"steps", v.row.steps},
                      {"eta_s", v.eta_s},
                      {"error", v.row.error},
                      {"plan", v.row.plan_name},
                      {"dut", v.row.dut},
                      {"label", v.row.label},
                      {"created", v.row.created_utc},
                      {"started", v.row.started_utc},
                      {"ended", v.row.ended_utc}};
  if (!v.prompt.empty()) j["prompt"] = v.prompt;
  if (!v.damaged.empty()) j["damaged"] = v.damaged;
  if (!v.live.is_null()) j["live"] = v.live;
  auto summary = nlohmann::json::parse(v.row.summary_json, nullptr, false);
  if (summary.is_object() && summary.contains("outcome")) j["outcome"] = summary["outcome"];
  if (summary.is_object() && summary.contains("stopped_early"))
    j["stopped_early"] = summary["stopped_early"];
  return j;
}

void StanddBackend::emit(const std::string& id, const std::string& event,
                         const nlohmann::json& data) {
  const auto v = sessions_.find(id);
  if (v == sessions_.end()) return;
  const std::uint64_t event_id = ++v->second.last_event_id;
  // A log the disk refuses costs only the replay of this event to a reconnecting client.
  if (auto ok = append_event(event_log_path(id), {event_id, event, data}); !ok)
    spdlog::error("session {}: event {} not logged: {}", id, event_id, ok.error().message);
  for (auto it = subscribers_.begin(); it != subscribers_.end();) {
    auto& s = **it;
    if (s.alive && s.primed && s.id == id && !s.sink(event_id, event, data)) s.alive = false;
    if (!s.alive) {
      it = subscribers_.erase(it);
    } else {
      ++it;
    }
  }
}

void StanddBackend::on_update(const SessionUpdate& u) {
  auto it = sessions_.find(u.id);
  if (it == sessions_.end()) return;
  View& v = it->second;
  const bool state_changed = v.row.state != u.state;
  v.row.state = u.state;
  v.row.step = u.step;
  v.row.steps = u.steps;
  v.row.error = u.error;
  v.eta_s = u.eta_s;
  v.prompt = u.prompt;
  if (u.live) v.live = *u.live;
  if (!u.started_utc.empty()) v.row.started_utc = u.started_utc;
  if (is_terminal(u.state)) v.row.ended_utc = u.ended_utc.empty() ? utc_now_iso() : u.ended_utc;
  if (u.summary) v.row.summary_json = u.summary->dump();
  if (u.unwritten_record)
    keep_file(SessionDir::path_for(config_.daemon.state_dir, u.id) + "/record.json",
              *u.unwritten_record);
  if (state_changed || u.step_row || is_terminal(u.state)) (void)save(v);
  if (u.step_row) {
    ++steps_total_;
    nlohmann::json data = view_json(v);
    data["row"] = *u.step_row;
    emit(u.id, "step", data);
  }
  if (state_changed) emit(u.id, "state", view_json(v));
  if (is_terminal(u.state)) {
    emit(u.id, "end", view_json(v));
    v.control.reset();
  }
  if (on_status) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "session %s: %s, step %d/%d, eta %.0f s", u.id.c_str(),
                  std::string(to_string(u.state)).c_str(), u.step, u.steps, u.eta_s);
    on_status(is_terminal(u.state) ? std::string("idle; last session ") + u.id + " " +
                                         std::string(to_string(u.state))
                                   : std::string(buf));
  }
}

bool StanddBackend::imu_streaming() const {
  if (!samples_ || samples_->last_sample_t_ns() == 0) return false;
  // A source that has lost its stream is not streaming even while its last sample is still
  // younger than the stall limit: a session started then would stall at once.
  if (imu_link_ && imu_link_->state() != ImuSupervisor::State::streaming) return false;
  const double age_s =
      static_cast<double>(monotonic_now_ns() - samples_->last_sample_t_ns()) * 1e-9;
  return age_s < imu_stall_s_;
}

std::optional<std::string> StanddBackend::held_fault() const {
  for (size_t i = 0; i < table_.state.axes.size() && i < config_.table.axes.size(); ++i) {
    const auto& a = table_.state.axes[i];
    if (!a.fault) continue;
    const auto& ax = config_.table.axes[i];
    return "axis " + ax.name + " holds a latched fault" +
           (a.watchdog ? " (the drive's communication watchdog tripped)" : "") +
           (ax.command.reset ? ": POST /v1/stand/reset (standctl reset) clears it"
                             : ": it has no command.reset value, clear it at the drive");
  }
  return std::nullopt;
}

// What keeps the stand from being ready, one sentence each; empty: ready.
std::vector<std::string> StanddBackend::stand_problems() const {
  std::vector<std::string> out;
  if (!table_.connected)
    out.push_back("table: link down" + (table_.error.empty() ? "" : ": " + table_.error));
  bool waiting = false;  // an operator at a prompt may have the door open
  for (const auto& [id, v] : sessions_) waiting = waiting || v.row.state == SessionState::waiting;
  for (size_t i = 0; i < table_.state.axes.size() && i < config_.table.axes.size(); ++i) {
    const auto& a = table_.state.axes[i];
    const std::string& name = config_.table.axes[i].name;
    if (a.fault)
      out.push_back("axis " + name + ": fault latched" +
                    (a.watchdog ? " (the drive's communication watchdog)" : ""));
    if (!a.interlock_ok && !waiting) out.push_back("axis " + name + ": interlock open");
  }
  if (!imu_streaming()) {
    std::string why = "IMU: not streaming";
    if (imu_link_ && imu_link_->state() == ImuSupervisor::State::reopening) why += ", reopening";
    if (samples_ && samples_->last_sample_t_ns() != 0)
      why += " (no sample for " +
             std::to_string(static_cast<int>(
                 static_cast<double>(monotonic_now_ns() - samples_->last_sample_t_ns()) * 1e-9)) +
             " s)";
    out.push_back(why);
  }
  return out;
}

ApiReply StanddBackend::health() {
  const std::vector<std::string> problems = stand_problems();
  nlohmann::json faults = nlohmann::json::array();
  bool interlock_ok = true;
  for (size_t i = 0; i < table_.state.axes.size() && i < config_.table.axes.size(); ++i) {
    const auto& a = table_.state.axes[i];
    if (a.fault) faults.push_back({{"axis", config_.table.axes[i].name}, {"watchdog", a.watchdog}});
    interlock_ok = interlock_ok && a.interlock_ok;
  }
  const bool ready = problems.empty();
  return ApiReply::json(ready ? 200 : 503, {{"status", ready ? "ok" : "degraded"},
                                            {"ready", ready},
                                            {"problems", problems},
                                            {"version", software_version()},
                                            {"station", config_.daemon.station},
                                            {"table_connected", table_.connected},
                                            {"faults", faults},
                                            {"interlock_ok", interlock_ok},
                                            {"imu_streaming", imu_streaming()},
                                            {"busy", busy()}});
}

ApiReply StanddBackend::stand() {
  nlohmann::json axes = nlohmann::json::object();
  // JSON objects have no order: axis_order gives the config's, base (outer) first.
  nlohmann::json axis_order = nlohmann::json::array();
  for (size_t i = 0; i < config_.table.axes.size(); ++i) {
    const config::TableAxis& ax = config_.table.axes[i];
    axis_order.push_back(ax.name);
    nlohmann::json a = {{"continuous", ax.continuous}, {"max_accel_dps2", ax.max_accel_dps2}};
    if (!ax.continuous) {
      a["min_deg"] = ax.min_deg;
      a["max_deg"] = ax.max_deg;
    }
    if (i < table_.state.axes.size()) {
      const auto& s = table_.state.axes[i];
      a["encoder_deg"] = s.encoder_deg;
      a["in_position"] = s.in_position;
      a["fault"] = s.fault;
      a["watchdog"] = s.watchdog;
      a["interlock_ok"] = s.interlock_ok;
    }
    axes[ax.name] = a;
  }
  nlohmann::json imu = nlohmann::json::object();
  if (imu_) {
    const auto st = imu_->stats();
    imu = {{"source", imu_->describe()}, {"rate_hz", st.rate_hz}, {"frames", st.frames},
           {"samples", st.samples},      {"errors", st.errors},   {"lost", st.lost}};
  }
  if (imu_link_) imu["link"] = imu_link_->to_json();
  if (samples_) {
    const int64_t last = samples_->last_sample_t_ns();
    imu["last_sample_age_s"] =
        last ? nlohmann::json(static_cast<double>(monotonic_now_ns() - last) * 1e-9) : nullptr;
    if (auto e = samples_->last_error()) imu["last_error"] = *e;
    if (const auto s = samples_->last_sample()) {
      imu["last_sample"] = {
          {"acc_mps2", {s->acc_mps2.x(), s->acc_mps2.y(), s->acc_mps2.z()}},
          {"gyro_radps", {s->gyro_radps.x(), s->gyro_radps.y(), s->gyro_radps.z()}}};
    }
  }
  return ApiReply::json(200, {{"station", config_.daemon.station},
                              {"table",
                               {{"connected", table_.connected},
                                {"error", table_.error},
                                {"modbus_errors", table_.modbus_errors},
                                {"axis_order", axis_order},
                                {"axes", axes}}},
                              {"imu", imu},
                              {"lab", lab_json()}});
}

int64_t StanddBackend::lab_outbox_depth() const {
  auto depth = store_.outbox_depth();
  return depth ? *depth : -1;  // -1: standd.db could not be read (its error is logged)
}

nlohmann::json StanddBackend::lab_json() const {
  if (!lab_) return nullptr;
  return lab_status_json(config_.lab, lab_->status(), lab_outbox_depth());
}

// Travel is planned from where the table was last read (0° where it never was).
TravelStart StanddBackend::travel_start(int first_step) const {
  TravelStart t;
  t.first_step = first_step;
  for (const auto& a : table_.state.axes) t.table_deg.push_back(a.encoder_deg);
  return t;
}

SessionJob StanddBackend::job_for(const View& v, StepProgram program,
                                  calibration::Positions finished, SessionDir dir) const {
  return SessionJob{v.row.id,       v.row.dut,         v.row.label,        config_.daemon.station,
                    config_sha256_, v.row.started_utc, std::move(program), std::move(finished),
                    std::move(dir)};
}

ApiReply StanddBackend::start(View& v, SessionJob job) {
  v.control = std::make_shared<SessionControl>();
  if (!worker_ || !worker_->submit(std::move(job), v.control))
    return ApiReply::error(409, "the stand is busy");
  return ApiReply::json(v.row.step == 0 ? 201 : 202, view_json(v));
}

Admission StanddBackend::admit(const nlohmann::json& plan) const {
  if (plan.is_object()) return admit_inline_plan(plan, config_, chain_, travel_start(0));
  PlanFile file = read_named_plan(plan.get<std::string>(), config_.daemon.plans_dirs);
  if (file.refusal) return {std::nullopt, *file.refusal};
  return admit_plan_text(file.text, file.path, config_, chain_, travel_start(0));
}

// Read at every call, so that a plan dropped into a plans_dir is listed at once; a few small
// files parsed on the io_context thread, nothing that waits on the table.
ApiReply StanddBackend::list_plans() {
  nlohmann::json plans = nlohmann::json::array();
  for (const std::string& name : list_plan_names(config_.daemon.plans_dirs)) {
    const PlanFile file = read_named_plan(name, config_.daemon.plans_dirs);
    if (file.refusal)
      plans.push_back(plan_error_json(name, file.path, file.refusal->message));
    else
      plans.push_back(describe_plan(name, file.text, file.path, config_, chain_, false).json);
  }
  return ApiReply::json(200, {{"plans", plans}});
}

ApiReply StanddBackend::get_plan(const std::string& name) {
  const PlanFile file = read_named_plan(name, config_.daemon.plans_dirs);
  if (file.refusal) return ApiReply::error(file.refusal->status, file.refusal->message);
  const PlanDescription d = describe_plan(name, file.text, file.path, config_, chain_, true);
  if (d.status != 200) return ApiReply::error(d.status, d.json.value("error", ""));
  return ApiReply::json(200, d.json);
}

// The body's shape has one rule, http::check_session_request: the router applies it before
// the call, and so does this for callers in the same process. Unknown keys are the backend's
// to refuse (the HTTP layer passes them through).
ApiReply StanddBackend::create_session(const nlohmann::json& body) {
  if (!body.is_object()) return ApiReply::error(400, "request body: expected a JSON object");
  if (auto err = http::check_session_request(body)) return ApiReply::json(400, err->to_json());
  for (const auto& [k, val] : body.items())
    if (k != "plan" && k != "dut" && k != "label") return ApiReply::error(400, k + ": unknown key");
  if (busy()) return ApiReply::error(409, "a session is already running");
  if (auto fault = held_fault()) return ApiReply::error(409, *fault);
  Admission a = admit(body["plan"]);
  if (!a.plan) return ApiReply::error(a.refusal.status, a.refusal.message);
  if (auto full = refuse_on_low_space()) return *full;

  View v;
  v.row.id = new_session_id();
  v.row.state = SessionState::queued;
  v.row.steps = static_cast<int>(a.plan->program.steps.size());
  v.row.plan_name = a.plan->name;
  v.row.dut = body.value("dut", "");
  v.row.label = body.value("label", "");
  v.row.created_utc = v.row.started_utc = utc_now_iso();
  auto dir = SessionDir::create(config_.daemon.state_dir, v.row.id, a.plan->plan_toml);
  if (!dir) {
    forget(v.row.id);
    return storage_refusal(dir.error().message);
  }
  if (auto ok = store_.upsert(v.row); !ok) {
    forget(v.row.id);
    return storage_refusal(ok.error().message);
  }
  v.eta_s = estimate_remaining_s(a.plan->program, 0, {}, config_.table);

  SessionJob job = job_for(v, std::move(a.plan->program), {}, std::move(*dir));
  const std::string id = v.row.id;
  View& stored = sessions_[id] = std::move(v);
  ++sessions_created_;
  emit(id, "state", view_json(stored));  // the log starts with the session's first state
  ApiReply reply = start(stored, std::move(job));
  if (reply.status >= 400) forget(id);  // never started: nothing of it stays
  return reply;
}

std::optional<ApiReply> StanddBackend::refuse_on_low_space() const {
  if (auto why = low_space(config_.daemon.state_dir, config_.daemon.min_free_mb))
    return ApiReply::error(507, "not enough free space: " + *why);
  return std::nullopt;
}

// 507 (Insufficient Storage) when the disk is full — by errno text, or because the free space
// is below min_free_mb now — 503 for other storage faults (EIO, permissions).
ApiReply StanddBackend::storage_refusal(const std::string& message) const {
  spdlog::error("storage: {}", message);
  const bool full = message.find(std::strerror(ENOSPC)) != std::string::npos ||
                    message.find(std::strerror(EDQUOT)) != std::string::npos ||
                    low_space(config_.daemon.state_dir, config_.daemon.min_free_mb).has_value();
  return ApiReply::error(full ? 507 : 503, message);
}

void StanddBackend::forget(const std::string& id) {
  sessions_.erase(id);
  pending_.row_written(id);
  if (auto ok = store_.remove(id); !ok) spdlog::error("{}", ok.error().message);
  std::error_code ec;
  std::filesystem::remove_all(SessionDir::path_for(config_.daemon.state_dir, id), ec);
  if (ec) spdlog::error("cannot remove the directory of refused session {}: {}", id, ec.message());
}

ApiReply StanddBackend::list_sessions() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [id, v] : sessions_) list.push_back(view_json(v));
  return ApiReply::json(200, {{"sessions", list}});
}

ApiReply StanddBackend::get_session(const std::string& id) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return ApiReply::error(404, "no session " + id);
  return ApiReply::json(200, view_json(it->second));
}

ApiReply StanddBackend::session_action(const std::string& id, std::string_view action) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return ApiReply::error(404, "no session " + id);
  View& v = it->second;
  if (action == "abort") {
    if (is_terminal(v.row.state) || !v.control)
      return ApiReply::error(409, "session " + id + " is " + std::string(to_string(v.row.state)));
    v.control->abort = true;
    return ApiReply::json(202, view_json(v));
  }
  if (action == "confirm") {
    if (v.row.state != SessionState::waiting || !v.control)
      return ApiReply::error(409, "session " + id + " is not waiting for a confirm");
    ++v.control->confirms;
    return ApiReply::json(200, view_json(v));
  }
  if (action == "resume") {
    if (v.row.state != SessionState::interrupted)
      return ApiReply::error(409, "only an interrupted session can be resumed; " + id + " is " +
                                      std::string(to_string(v.row.state)));
    if (busy()) return ApiReply::error(409, "a session is already running");
    if (auto fault = held_fault()) return ApiReply::error(409, *fault);
    if (auto full = refuse_on_low_space()) return *full;
    SessionDir dir(SessionDir::path_for(config_.daemon.state_dir, id));
    auto text = dir.read("plan.toml");
    if (!text) return ApiReply::error(500, text.error().message);
    auto positions = dir.read_positions();
    if (!positions) return ApiReply::error(500, positions.error().message);
    Admission a = admit_plan_text(*text, dir.path() + "/plan.toml", config_, chain_,
                                  travel_start(next_step_index(*positions)));
    if (!a.plan) return ApiReply::error(a.refusal.status, a.refusal.message);
    v.row.state = SessionState::queued;
    v.row.step = static_cast<int>(positions->size());
    v.row.error.clear();
    (void)save(v);
    SessionJob job = job_for(v, std::move(a.plan->program), std::move(*positions), std::move(dir));
    emit(id, "state", view_json(v));
    ApiReply reply = start(v, std::move(job));
    if (reply.status >= 400) {
      v.row.state = SessionState::interrupted;
      (void)save(v);
    }
    return reply.status >= 400 ? reply : ApiReply::json(202, view_json(v));
  }
  return ApiReply::error(404, "no action " + std::string(action));
}

ApiReply StanddBackend::result(const std::string& id) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return ApiReply::error(404, "no session " + id);
  SessionDir dir(SessionDir::path_for(config_.daemon.state_dir, id));
  if (it->second.row.state != SessionState::done || !dir.exists("result.json"))
    return ApiReply::error(409, "session " + id + " has no result (state " +
                                    std::string(to_string(it->second.row.state)) + ")");
  auto text = dir.read("result.json");
  if (!text) return ApiReply::error(500, text.error().message);
  auto doc = nlohmann::json::parse(*text, nullptr, false);
  if (auto rec = dir.read("record.json"); rec) {
    auto r = nlohmann::json::parse(*rec, nullptr, false);
    if (r.is_object() && doc.is_object()) doc["record"] = r;
  }
  return ApiReply::json(200, doc);
}

ApiReply StanddBackend::positions_csv(const std::string& id) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return ApiReply::error(404, "no session " + id);
  SessionDir dir(SessionDir::path_for(config_.daemon.state_dir, id));
  if (!dir.exists("positions.csv"))
    return ApiReply::error(409, "session " + id + " has no finished step yet");
  auto text = dir.read("positions.csv");
  if (!text) return ApiReply::error(500, text.error().message);
  return {200, "text/csv", *text};
}

ApiReply StanddBackend::samples_npy(const std::string& id, int index) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return ApiReply::error(404, "no session " + id);
  if (index < 0 || index > 999999) return ApiReply::error(404, "no step " + std::to_string(index));
  SessionDir dir(SessionDir::path_for(config_.daemon.state_dir, id));
  const std::string name = SessionDir::samples_name(index);
  if (!dir.exists(name))
    return ApiReply::error(404,
                           "session " + id + " has no samples of step " + std::to_string(index));
  auto data = dir.read(name);
  if (!data) return ApiReply::error(500, data.error().message);
  return {200, "application/octet-stream", std::move(*data)};
}

namespace {

void add_imu_metrics(http::PrometheusText& m, const drivers::ImuStats& st) {
  const auto counter = [&m](std::string_view name, std::string_view help, double value) {
    m.family(name, "counter", help);
    m.sample(name, value);
  };
  counter("standd_imu_frames_total", "IMU frames decoded.", static_cast<double>(st.frames));
  counter("standd_imu_samples_total", "IMU samples completed.", static_cast<double>(st.samples));
  counter("standd_imu_decode_errors_total", "Malformed frames.", static_cast<double>(st.errors));
  counter("standd_imu_lost_total", "Samples missing by counter.", static_cast<double>(st.lost));
  m.family("standd_imu_rate_hz", "gauge", "IMU sample rate.");
  m.sample("standd_imu_rate_hz", st.rate_hz);
}

}  // namespace

ApiReply StanddBackend::metrics() {
  http::PrometheusText m;
  std::map<SessionState, int> by_state;
  for (const auto& [id, v] : sessions_) ++by_state[v.row.state];
  m.family("standd_sessions", "gauge", "Sessions in the index by state.");
  for (const SessionState s : kAllSessionStates)
    m.sample("standd_sessions", by_state[s], {{"state", to_string(s)}});
  m.family("standd_sessions_created_total", "counter", "Sessions created since start.");
  m.sample("standd_sessions_created_total", static_cast<double>(sessions_created_));
  m.family("standd_steps_total", "counter", "Steps finished since start.");
  m.sample("standd_steps_total", static_cast<double>(steps_total_));
  if (imu_) add_imu_metrics(m, imu_->stats());
  add_table_metrics(m);
  if (imu_link_) {
    m.family("standd_imu_reopens_total", "counter", "IMU reopenings since start.");
    m.sample("standd_imu_reopens_total", static_cast<double>(imu_link_->reopens()));
  }
  if (lab_) add_lab_metrics(m, lab_->status(), lab_outbox_depth());
  return {200, std::string(http::kPrometheusContentType), m.str()};
}

void StanddBackend::add_table_metrics(http::PrometheusText& m) const {
  m.family("standd_modbus_errors_total", "counter", "Table transport errors.");
  m.sample("standd_modbus_errors_total", static_cast<double>(table_.modbus_errors));
  m.family("standd_table_connected", "gauge", "1 while the table link is up.");
  m.sample("standd_table_connected", table_.connected ? 1 : 0);
  m.family("standd_ready", "gauge", "1 while the stand is ready (GET /v1/health answers ok).");
  m.sample("standd_ready", stand_problems().empty() ? 1 : 0);
  m.family("standd_axis_fault", "gauge", "1 while the axis's drive holds a fault.");
  for (size_t i = 0; i < table_.state.axes.size() && i < config_.table.axes.size(); ++i)
    m.sample("standd_axis_fault", table_.state.axes[i].fault ? 1 : 0,
             {{"axis", config_.table.axes[i].name}});
  m.family("standd_moves_total", "counter", "Table moves completed.");
  m.sample("standd_moves_total", static_cast<double>(table_.moves));
  m.family("standd_move_seconds_total", "counter", "Time spent moving.");
  m.sample("standd_move_seconds_total", table_.move_seconds_total);
  m.family("standd_last_move_seconds", "gauge", "Duration of the last move.");
  m.sample("standd_last_move_seconds", table_.last_move_s);
}

namespace {

// The reply to POST /v1/stand/reset: what cleared and what did not (docs/api.md).
ApiReply reset_reply(const ResetReport& r) {
  if (!r.error.empty())
    return ApiReply::error(r.error.rfind("table link down", 0) == 0 ? 503 : 409, r.error);
  nlohmann::json cleared = nlohmann::json::array(), still = nlohmann::json::array();
  nlohmann::json axes = nlohmann::json::object();
  for (const AxisReset& a : r.axes) {
    axes[a.axis] = {{"fault_before", a.fault_before},
                    {"watchdog_before", a.watchdog_before},
                    {"reset_written", a.reset_written},
                    {"fault_after", a.fault_after}};
    if (!a.error.empty()) axes[a.axis]["error"] = a.error;
    if (a.fault_before && !a.fault_after) cleared.push_back(a.axis);
    if (a.fault_after)
      still.push_back(
          {{"axis", a.axis},
           {"reason",
            a.error.empty() ? "the fault came back or did not clear within 2 s" : a.error}});
  }
  return ApiReply::json(still.empty() ? 200 : 409,
                        {{"cleared", cleared}, {"still_faulted", still}, {"axes", axes}});
}

std::string names_of(const nlohmann::json& list) {
  std::string out;
  for (const auto& e : list)
    out +=
        (out.empty() ? "" : ", ") + (e.is_string() ? e.get<std::string>() : e.value("axis", "?"));
  return out.empty() ? "none" : out;
}

}  // namespace

void StanddBackend::stand_reset(const std::string& who, ReplyHandler done) {
  const std::string by = who.empty() ? "a client" : who;
  if (busy() || !worker_) {
    spdlog::warn("audit: stand reset by {} refused: a session is running", by);
    return done(ApiReply::error(409, "a session is running: a reset is for an idle stand"));
  }
  // One answer, whichever comes first: the table thread's report or the deadline.
  auto reply = std::make_shared<ReplyHandler>(std::move(done));
  auto timer = std::make_shared<boost::asio::steady_timer>(io_, std::chrono::seconds(10));
  auto answer = [reply, timer, by](ApiReply r) {
    if (!*reply) return;
    timer->cancel();
    const auto doc = nlohmann::json::parse(r.body, nullptr, false);
    if (r.status == 200 || doc.contains("cleared"))
      spdlog::warn("audit: stand reset by {}: cleared {}; still faulted {}", by,
                   names_of(doc.value("cleared", nlohmann::json::array())),
                   names_of(doc.value("still_faulted", nlohmann::json::array())));
    else
      spdlog::warn("audit: stand reset by {} failed: {}", by, doc.value("error", r.body));
    auto handler = std::move(*reply);
    *reply = nullptr;
    handler(std::move(r));
  };
  timer->async_wait([answer](const boost::system::error_code& ec) {
    if (!ec) answer(ApiReply::error(504, "the table thread did not answer within 10 s"));
  });
  std::weak_ptr<bool> alive = alive_;
  spdlog::warn("audit: stand reset requested by {}", by);
  const bool queued = worker_->submit_reset([&io = io_, alive, answer](const ResetReport& r) {
    boost::asio::post(io, [alive, answer, r] {
      if (!alive.expired()) answer(reset_reply(r));
    });
  });
  if (!queued) answer(ApiReply::error(409, "the table is busy (a session or another reset)"));
}

std::shared_ptr<void> StanddBackend::subscribe_events(const std::string& id,
                                                      std::optional<std::uint64_t> after_id,
                                                      EventSink sink, ApiReply& error) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) {
    error = ApiReply::error(404, "no session " + id);
    return nullptr;
  }
  auto sub = std::make_shared<Subscriber>(Subscriber{id, std::move(sink), true, false});
  subscribers_.push_back(sub);
  // The first events go out on the next turn of the loop, after the caller holds the handle.
  // Until then emit() passes this subscriber by: what it emits meanwhile is in the log (for a
  // replay) or in the state sent (otherwise).
  std::weak_ptr<Subscriber> weak = sub;
  std::weak_ptr<bool> alive = alive_;
  boost::asio::post(io_, [this, weak, alive, id, after_id] {
    auto s = weak.lock();
    if (!s || alive.expired() || !s->alive) return;
    auto v = sessions_.find(id);
    if (v == sessions_.end()) return;
    s->alive = prime(*s, v->second, after_id);
    s->primed = true;
  });
  // The handle: dropping it marks the subscriber dead; emit() removes it.
  return std::shared_ptr<void>(new int(0), [weak](int* p) {
    delete p;
    if (auto s = weak.lock()) s->alive = false;
  });
}

// Last-Event-ID N (not beyond the last id): the logged events after N. An "end" followed by
// more events (an interrupted session that was resumed) is passed over: the stream would stop
// there. Without N, or when the log cannot be read: the state now, with the id of the last
// event (the state as of that event). A finished session whose replay has no "end" gets it.
bool StanddBackend::prime(Subscriber& s, const View& v, std::optional<std::uint64_t> after_id) {
  const auto data = view_json(v);
  const std::uint64_t last = v.last_event_id;
  bool ended = false;
  bool replayed = false;
  if (after_id && *after_id <= last) {
    if (auto log = read_event_log(event_log_path(v.row.id), *after_id); log) {
      replayed = true;
      const auto& events = log->events;
      for (std::size_t i = 0; i < events.size(); ++i) {
        const auto& e = events[i];
        if (e.event == "end" && i + 1 < events.size()) continue;
        if (!s.sink(e.id, e.event, e.data)) return false;
        ended = ended || e.event == "end";
      }
    } else {
      spdlog::error("session {}: {}", v.row.id, log.error().message);
    }
  }
  if (!replayed && !s.sink(last, "state", data)) return false;
  if (is_terminal(v.row.state) && !ended && !s.sink(last, "end", data)) return false;
  return true;
}

}  // namespace calstand::daemon
