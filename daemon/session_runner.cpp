#include "daemon/session_runner.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>

#include "daemon/clock.hpp"
#include "daemon/heartbeat_keeper.hpp"
#include "planning/travel_plan.hpp"
#include "session/adaptive_dwell.hpp"
#include "session/program_travel.hpp"
#include "session/session_result.hpp"
#include "session/stop_rule.hpp"

namespace calstand::daemon {

using calibration::kDegToRad;

namespace {

struct Moments {
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero(), gyro_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_sd = Eigen::Vector3d::Zero(), gyro_sd = Eigen::Vector3d::Zero();
  size_t n = 0;
};

Moments moments(const std::vector<drivers::ImuSample>& s, size_t begin, size_t end) {
  Moments m;
  m.n = end - begin;
  if (m.n == 0) return m;
  for (size_t i = begin; i < end; ++i) {
    m.acc_mean += s[i].acc_mps2;
    m.gyro_mean += s[i].gyro_radps;
  }
  m.acc_mean /= static_cast<double>(m.n);
  m.gyro_mean /= static_cast<double>(m.n);
  if (m.n < 2) return m;
  for (size_t i = begin; i < end; ++i) {
    m.acc_sd += (s[i].acc_mps2 - m.acc_mean).cwiseAbs2();
    m.gyro_sd += (s[i].gyro_radps - m.gyro_mean).cwiseAbs2();
  }
  m.acc_sd = (m.acc_sd / static_cast<double>(m.n - 1)).cwiseSqrt();
  m.gyro_sd = (m.gyro_sd / static_cast<double>(m.n - 1)).cwiseSqrt();
  return m;
}

// The two halves of the window agree within 5σ of their mean difference (plus a floor for
// quantised outputs whose sample sd can be 0): the IMU no longer sees the table ring. On a
// rate step only the gyroscope is judged: the specific force turns with the table.
bool halves_agree(const Moments& a, const Moments& b, bool check_acc) {
  constexpr double kAccFloor_mps2 = 2e-3, kGyroFloor_radps = 2e-4;
  for (int k = 0; k < 3; ++k) {
    const double acc_tol =
        5.0 * std::sqrt(a.acc_sd[k] * a.acc_sd[k] / a.n + b.acc_sd[k] * b.acc_sd[k] / b.n) +
        kAccFloor_mps2;
    const double gyro_tol =
        5.0 * std::sqrt(a.gyro_sd[k] * a.gyro_sd[k] / a.n + b.gyro_sd[k] * b.gyro_sd[k] / b.n) +
        kGyroFloor_radps;
    if (check_acc && std::abs(a.acc_mean[k] - b.acc_mean[k]) > acc_tol) return false;
    if (std::abs(a.gyro_mean[k] - b.gyro_mean[k]) > gyro_tol) return false;
  }
  return true;
}

// Mean of angle reads that may straddle ±180°: averaged as offsets from the first read.
double mean_angle_deg(const std::vector<double>& reads) {
  if (reads.empty()) return 0.0;
  double sum = 0.0;
  for (double r : reads) sum += std::remainder(r - reads.front(), 360.0);
  return reads.front() + sum / static_cast<double>(reads.size());
}

// The attitude of a prompt step: the stand's attitude turned by the smallest rotation that
// makes its predicted "up" agree with the measured specific force. The rotation about the
// vertical stays the stand's: one vector cannot give it, and the scalar method needs no more.
Eigen::Matrix3d attitude_from_measurement(const Eigen::Matrix3d& A_stand,
                                          const Eigen::Vector3d& acc_mean) {
  const Eigen::Vector3d up_pred = A_stand * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_meas = acc_mean.normalized();
  const Eigen::Vector3d axis = up_pred.cross(up_meas);
  const double angle = std::atan2(axis.norm(), up_pred.dot(up_meas));
  if (axis.norm() < 1e-12) {
    if (angle < 1.0) return A_stand;
    // Upside down: any perpendicular axis will do.
    const Eigen::Vector3d perp = up_pred.unitOrthogonal();
    return calibration::rotation_about(perp, M_PI) * A_stand;
  }
  return calibration::rotation_about(axis.normalized(), angle) * A_stand;
}

nlohmann::json step_summary(const calibration::Position& p) {
  nlohmann::json enc = nlohmann::json::object();
  for (const auto& [k, v] : p.enc_deg) enc[k] = v;
  // The commanded angles beside the encoder's: /v1/stand has no commanded angle, and the
  // dashboard's stand view shows the latest step's from here.
  nlohmann::json cmd = nlohmann::json::object();
  for (const auto& [k, v] : p.cmd_deg) cmd[k] = v;
  return {{"index", p.index},
          {"kind", p.kind == calibration::StepKind::rate_step ? "rate" : "static"},
          {"samples", p.samples},
          {"cmd_deg", cmd},
          {"enc_deg", enc},
          {"acc", {p.acc_mean_mps2.x(), p.acc_mean_mps2.y(), p.acc_mean_mps2.z()}},
          {"gyro", {p.gyro_mean_radps.x(), p.gyro_mean_radps.y(), p.gyro_mean_radps.z()}}};
}

}  // namespace

double estimate_remaining_s(const StepProgram& program, int next,
                            const std::vector<double>& from_deg, const config::TableConfig& table,
                            const std::vector<bool>& skipped) {
  std::vector<double> at = from_deg;
  at.resize(table.axes.size(), 0.0);
  double total = 0.0;
  for (size_t i = static_cast<size_t>(std::max(0, next)); i < program.steps.size(); ++i) {
    if (i < skipped.size() && skipped[i]) continue;
    const ProgramStep& s = program.steps[i];
    double move_s = 0.0;
    for (size_t a = 0; a < table.axes.size(); ++a) {
      // The planned target, else (not planned yet) the plan's angle.
      std::optional<double> to = a < s.target_deg.size() ? s.target_deg[a] : std::nullopt;
      if (!to && s.target_deg.empty() && a < s.angles_deg.size()) to = s.angles_deg[a];
      if (!to) continue;
      move_s = std::max(move_s, plans::move_duration_s(*to - at[a], table.axes[a].max_rate_dps,
                                                       table.axes[a].max_accel_dps2));
      at[a] = *to;
    }
    total += move_s + s.settle_s;
    if (s.kind == ProgramStep::Kind::rate_step && s.rate_dps != 0.0) {
      const double v = std::abs(s.rate_dps);
      const double accel = table.axes[static_cast<size_t>(s.rate_axis)].max_accel_dps2;
      total += s.revolutions * 360.0 / v + 2.0 * v / accel;  // + spin-up and braking
      at[static_cast<size_t>(s.rate_axis)] +=
          plans::spin_travel_deg(s.rate_dps, s.revolutions, s.settle_s, accel, 0.0);
    } else {
      total += s.dwell_s;
    }
  }
  return total;
}

SessionRunner::SessionRunner(const config::StandConfig& config,
                             const calibration::StandChain& chain, drivers::TableDriver& table,
                             SampleBuffer& samples, SessionControl& control, Publish publish,
                             PublishTable publish_table, RunnerOptions options,
                             const HeartbeatKeeper* heartbeat)
    : config_(config),
      chain_(chain),
      table_(table),
      samples_(samples),
      control_(control),
      publish_(std::move(publish)),
      publish_table_(std::move(publish_table)),
      options_(options),
      heartbeat_(heartbeat) {}

void SessionRunner::sleep_poll() {
  std::this_thread::sleep_for(
      std::chrono::milliseconds(std::max(1, config_.table.poll_interval_ms)));
}

int next_step_index(const calibration::Positions& finished) {
  return finished.empty() ? 0 : finished.back().index + 1;
}

SessionUpdate session_update(const SessionJob& job, SessionState state) {
  SessionUpdate u;
  u.id = job.id;
  u.state = state;
  u.step = static_cast<int>(job.finished.size());
  u.steps = static_cast<int>(job.program.steps.size());
  u.started_utc = job.started_utc;
  return u;
}

SessionUpdate SessionRunner::update(SessionState state) const {
  SessionUpdate u = session_update(job_, state);
  if (!live_json_.is_null()) u.live = live_json_;
  return u;
}

void SessionRunner::publish(SessionState state, const std::string& error,
                            std::optional<std::string> unwritten_record) {
  SessionUpdate u = update(state);
  u.eta_s = is_terminal(state) ? 0.0 : eta_s();
  u.error = error;
  u.prompt = state == SessionState::waiting ? prompt_ : "";
  u.unwritten_record = std::move(unwritten_record);
  publish_(u);
}

void SessionRunner::add_to_live(const calibration::Position& p) {
  if (!live_) return;
  const auto i = static_cast<size_t>(p.index);
  if (i < job_.program.steps.size() && job_.program.steps[i].allan_record) return;
  std::string why;
  if (!live_->add(p, &why)) {
    if (p.kind != calibration::StepKind::rate_step)
      spdlog::warn("session {}: step {} not in the live estimate: {}", job_.id, p.index, why);
    return;
  }
  live_json_ = live_->to_json();
}

void SessionRunner::stop_table(const std::string& why) {
  auto ok = table_.stop_all();
  if (!ok) {
    spdlog::error("session {}: stop after {}: {}", job_.id, why, ok.error().message);
  } else {
    spdlog::warn("session {}: table stopped: {}", job_.id, why);
  }
}

SessionRunner::MaybeHalt SessionRunner::check_flags() {
  if (control_.interrupt) return Halt{SessionState::interrupted, "standd is stopping"};
  if (control_.abort) return Halt{SessionState::aborted, "aborted by request"};
  return std::nullopt;
}

// A fault and what caused it, as far as standd can tell.
std::string SessionRunner::fault_reason(size_t axis, const drivers::AxisState& s) const {
  std::string why = "axis " + config_.table.axes[axis].name + ": fault bit set";
  if (s.watchdog)
    return why + " (the drive's communication watchdog tripped: its watchdog bit is set)";
  if (config_.table.heartbeat) {
    // Now (the drive may have just tripped), or lately (the heartbeat may have recovered).
    const int64_t now = monotonic_now_ns(), last = table_.last_heartbeat_ok_ns();
    std::optional<double> gap;
    if (last != 0 && now - last > int64_t{config_.table.heartbeat->watchdog_ms} * 1'000'000)
      gap = static_cast<double>(now - last) * 1e-9;
    if (!gap && heartbeat_) gap = heartbeat_->watchdog_gap_s(now, 5.0);
    if (gap) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    " (the drive's communication watchdog, most likely: no heartbeat reached it "
                    "for %.1f s, beyond watchdog_ms %d)",
                    *gap, config_.table.heartbeat->watchdog_ms);
      return why + buf;
    }
  }
  return why;
}

SessionRunner::MaybeHalt SessionRunner::check_axes(const drivers::TableState& state) {
  for (size_t i = 0; i < state.axes.size(); ++i) {
    if (state.axes[i].fault) return Halt{SessionState::failed, fault_reason(i, state.axes[i])};
    if (!state.axes[i].interlock_ok && prompt_.empty())
      return Halt{SessionState::failed,
                  "axis " + config_.table.axes[i].name + ": interlock open, no motion allowed"};
  }
  return std::nullopt;
}

void SessionRunner::watch_all(Motion mode) {
  for (AxisWatch& w : watch_) w.set(mode);
}

// The travel guard (header): where each limited axis would stop if the stop went out now.
SessionRunner::MaybeHalt SessionRunner::guard(const drivers::TableState& state, int64_t t_ns) {
  constexpr double kMinRate_dps = 1.0;  // slower is a ring or a creep, not a runaway
  constexpr double kSlack_deg = 0.05;   // encoder noise and a settling ring at a limit
  constexpr double kOvershoot_deg = 2.0;
  constexpr int64_t kBaseline_ns = 250'000'000, kMinBaseline_ns = 100'000'000;
  const double react_s = 2.0 * std::max(1, config_.table.poll_interval_ms) * 1e-3 + 0.02;
  watch_.resize(state.axes.size());
  for (size_t i = 0; i < state.axes.size(); ++i) {
    AxisWatch& w = watch_[i];
    const double theta = state.axes[i].encoder_deg;
    // The time of this axis's encoder read: a poll's reads spread over several transactions.
    const int64_t t = state.axes[i].encoder_t_ns != 0 ? state.axes[i].encoder_t_ns : t_ns;
    // The rate over the last kBaseline (or what there is of it): two reads a poll apart can
    // be stamped tens of ms off on a loaded host, which alone would fake a runaway.
    while (w.reads.size() > 1 && t - w.reads[1].first >= kBaseline_ns) w.reads.pop_front();
    double v = 0.0;  // unknown until the reads span kMinBaseline
    if (!w.reads.empty() && t - w.reads.front().first >= kMinBaseline_ns)
      v = (theta - w.reads.front().second) /
          (static_cast<double>(t - w.reads.front().first) * 1e-9);
    w.reads.emplace_back(t, theta);
    const config::TableAxis& ax = config_.table.axes[i];
    if (ax.continuous || w.mode == Motion::braking) continue;
    double vg = v;
    if (w.mode == Motion::spinning && std::abs(w.rate_dps) > std::abs(v)) vg = w.rate_dps;
    if (std::abs(vg) < kMinRate_dps) continue;
    // A move that goes the way it was told and has not passed its (checked) target by more
    // than kOvershoot (a stand's angle error: the drive's idea of the target is not the
    // encoder's), or that the drive reports finished, is the drive's to finish; one that heads
    // the other way or runs on past its target is judged like a spin.
    if (w.mode == Motion::moving) {
      const double dir = w.target_deg > w.from_deg ? 1.0 : w.target_deg < w.from_deg ? -1.0 : 0.0;
      const bool on_course = vg * dir > 0 && (w.target_deg - theta) * dir > -kOvershoot_deg;
      if (on_course || state.axes[i].in_position) continue;
    }
    const double a = ax.max_accel_dps2;
    const double reach = theta + vg * react_s + std::copysign(vg * vg / (2 * a), vg);
    const bool past_max = vg > 0 && reach > ax.max_deg + kSlack_deg;
    const bool past_min = vg < 0 && reach < ax.min_deg - kSlack_deg;
    if (!past_max && !past_min) continue;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "axis %s: stopped before its soft limit: at %.2f° turning at %+.1f°/s it would "
                  "come to rest at %.2f° (%.2f s to react, braking at max_accel_dps2 %g), beyond "
                  "%s %g°",
                  ax.name.c_str(), theta, vg, reach, react_s, a, past_max ? "max_deg" : "min_deg",
                  past_max ? ax.max_deg : ax.min_deg);
    stop_table(buf);
    watch_all(Motion::braking);
    return Halt{SessionState::failed, buf};
  }
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::poll(drivers::TableState& state) {
  if (auto h = check_flags()) return h;
  int64_t t_read = 0;
  for (;;) {
    auto read = table_.read_state();
    t_read = monotonic_now_ns();
    if (read) {
      consecutive_read_errors_ = 0;
      state = *read;
      break;
    }
    if (++consecutive_read_errors_ >= options_.max_consecutive_read_errors)
      return Halt{SessionState::failed, "table link lost: " + read.error().message};
    spdlog::warn("session {}: table read failed ({}), retrying", job_.id, read.error().message);
    sleep_poll();
    if (auto h = check_flags()) return h;
  }
  encoder_deg_.resize(state.axes.size());
  for (size_t i = 0; i < state.axes.size(); ++i) encoder_deg_[i] = state.axes[i].encoder_deg;
  table_snapshot_.connected = true;
  table_snapshot_.error.clear();
  table_snapshot_.state = state;
  table_snapshot_.modbus_errors = table_.error_count();
  publish_table_(table_snapshot_);
  if (auto h = check_axes(state)) return h;
  if (auto h = guard(state, t_read)) return h;
  const int64_t last = samples_.last_sample_t_ns();
  const double silent_s = static_cast<double>(monotonic_now_ns() - last) * 1e-9;
  if (last == 0 || silent_s > options_.imu_stall_s)
    return Halt{SessionState::failed,
                "IMU stalled: no sample for " + std::to_string(static_cast<int>(silent_s)) + " s"};
  return std::nullopt;
}

// The steps still to run, planned from the encoders (a resumed session from where the table
// stands now, not from where the interrupted run left it).
SessionRunner::MaybeHalt SessionRunner::plan_travel_from_here() {
  const int first = next_step_index(job_.finished);
  const plans::TravelPlan travel =
      plan_program_travel(job_.program, config_.table, encoder_deg_, first);
  if (travel.refusal)
    return Halt{SessionState::failed,
                std::string("travel from where the table stands: ") + travel.refusal->error.what()};
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::preflight() {
  publish(SessionState::homing);
  if (!table_.connected()) {
    if (auto ok = table_.connect(); !ok)
      return Halt{SessionState::failed, "table: " + ok.error().message};
  }
  // Give a freshly started IMU a moment to deliver its first samples.
  const int64_t deadline = monotonic_now_ns() + static_cast<int64_t>(options_.imu_stall_s * 1e9);
  while (samples_.last_sample_t_ns() == 0 && monotonic_now_ns() < deadline) {
    if (auto h = check_flags()) return h;
    sleep_poll();
  }
  drivers::TableState state;
  watch_.assign(config_.table.axes.size(), AxisWatch{});
  if (auto h = poll(state)) return h;
  commanded_deg_ = encoder_deg_;
  return plan_travel_from_here();
}

// A motion command is a write of the target (or rate) and then of the command word: both
// idempotent, so one rejected request (a Modbus exception, a timeout after the driver's own
// retries) is tried once more before the session fails.
Result<void> SessionRunner::command_with_retry(const std::function<Result<void>()>& command) {
  auto ok = command();
  if (ok) return ok;
  spdlog::warn("session {}: command failed ({}), trying once more", job_.id, ok.error().message);
  sleep_poll();
  return command();
}

SessionRunner::MaybeHalt SessionRunner::move_to(
    const std::vector<std::optional<double>>& target_deg) {
  publish(SessionState::moving);
  drivers::TableState state;
  if (auto h = poll(state)) return h;  // fault and interlock checked before any command
  std::vector<std::optional<double>> to(config_.table.axes.size());
  for (size_t i = 0; i < to.size() && i < target_deg.size(); ++i) {
    if (!target_deg[i]) continue;
    const auto& ax = config_.table.axes[i];
    double t = *target_deg[i];
    // Slip rings: any equivalent will do; the nearest one to where the axis is.
    if (ax.continuous) t += 360.0 * std::round((encoder_deg_[i] - t) / 360.0);
    // Soft limits: planned at admission and at the session's start; checked again here,
    // right before the command.
    if (!ax.continuous && (t < ax.min_deg - 1e-9 || t > ax.max_deg + 1e-9))
      return Halt{SessionState::failed,
                  "axis " + ax.name + ": target " + std::to_string(t) + "° outside soft limits"};
    to[i] = t;
  }
  if (std::none_of(to.begin(), to.end(), [](const auto& t) { return t.has_value(); }))
    return std::nullopt;
  const int64_t t0 = monotonic_now_ns();
  for (size_t i = 0; i < to.size(); ++i) {
    if (!to[i]) continue;
    if (auto ok = command_with_retry([&] { return table_.move_to(static_cast<int>(i), *to[i]); });
        !ok)
      return Halt{SessionState::failed,
                  "move " + config_.table.axes[i].name + ": " + ok.error().message};
    commanded_deg_[i] = *to[i];
    watch_[i].set(Motion::moving);
    watch_[i].from_deg = encoder_deg_[i];
    watch_[i].target_deg = *to[i];
  }
  const int64_t deadline = t0 + static_cast<int64_t>(config_.table.move_timeout_s * 1e9);
  for (;;) {
    sleep_poll();
    if (auto h = poll(state)) return h;
    if (std::all_of(state.axes.begin(), state.axes.end(), [](auto& a) { return a.in_position; }))
      break;
    if (monotonic_now_ns() > deadline)
      return Halt{SessionState::failed, "move did not reach its target within move_timeout_s"};
  }
  watch_all(Motion::still);
  const double move_s = static_cast<double>(monotonic_now_ns() - t0) * 1e-9;
  ++table_snapshot_.moves;
  table_snapshot_.last_move_s = move_s;
  table_snapshot_.move_seconds_total += move_s;
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::spin(int axis, double rate_dps) {
  publish(SessionState::moving);
  drivers::TableState state;
  if (auto h = poll(state)) return h;
  const auto& ax = config_.table.axes[axis];
  if (std::abs(rate_dps) > ax.max_rate_dps)
    return Halt{SessionState::failed, "axis " + ax.name + ": rate above max_rate_dps"};
  watch_[static_cast<size_t>(axis)].set(Motion::spinning);
  watch_[static_cast<size_t>(axis)].rate_dps = rate_dps;
  if (auto ok = command_with_retry([&] { return table_.start_rate(axis, rate_dps); }); !ok)
    return Halt{SessionState::failed, "spin " + ax.name + ": " + ok.error().message};
  const int64_t deadline =
      monotonic_now_ns() + static_cast<int64_t>(config_.table.move_timeout_s * 1e9);
  for (;;) {
    sleep_poll();
    if (auto h = poll(state)) return h;
    if (state.axes[axis].in_position) return std::nullopt;
    if (monotonic_now_ns() > deadline)
      return Halt{SessionState::failed, "axis " + ax.name + " did not reach its rate in time"};
  }
}

SessionRunner::MaybeHalt SessionRunner::settle(double settle_s, bool encoders_still) {
  publish(SessionState::settling);
  drivers::TableState state;
  const int64_t t0 = monotonic_now_ns();
  const int64_t min_end = t0 + static_cast<int64_t>(settle_s * 1e9);
  const int64_t deadline = min_end + static_cast<int64_t>(options_.settle_extra_timeout_s * 1e9);
  std::vector<double> previous;
  for (;;) {
    if (auto h = poll(state)) return h;
    const int64_t now = monotonic_now_ns();
    bool still = true;
    if (encoders_still && !previous.empty())
      for (size_t i = 0; i < encoder_deg_.size(); ++i)
        still = still && std::abs(encoder_deg_[i] - previous[i]) <= options_.encoder_stable_deg;
    if (encoders_still && previous.empty()) still = false;
    previous = encoder_deg_;
    if (now >= min_end && still) {
      const auto w = samples_.window_since(now - static_cast<int64_t>(options_.imu_window_s * 1e9));
      if (w.size() >= 20 && halves_agree(moments(w, 0, w.size() / 2),
                                         moments(w, w.size() / 2, w.size()), encoders_still))
        return std::nullopt;
    }
    if (now > deadline) return Halt{SessionState::failed, "the table or the IMU did not settle"};
    sleep_poll();
  }
}

SessionRunner::MaybeHalt SessionRunner::acquire(double duration_s, bool stop_at_end,
                                                const std::optional<plans::DwellTarget>& target,
                                                std::vector<std::vector<double>>& encoder_reads,
                                                std::vector<drivers::ImuSample>& samples,
                                                int64_t& t0, int64_t& t1) {
  publish(SessionState::acquiring);
  drivers::TableState state;
  samples_.begin_recording();
  t0 = monotonic_now_ns();
  int64_t end = t0 + static_cast<int64_t>(duration_s * 1e9);
  // Adaptive dwell: the samples stamped since t0, judged as they come (each once).
  DwellMoments judged;
  int64_t last_judged_ns = t0 - 1;
  WhiteDensities white;
  if (config_.imu.noise)
    white = {config_.imu.noise->acc_density_mps2_per_rthz,
             config_.imu.noise->gyro_density_radps_per_rthz};
  for (;;) {
    if (auto h = poll(state)) {
      samples_.take_recording();
      return h;
    }
    encoder_reads.push_back(encoder_deg_);
    const int64_t now = monotonic_now_ns();
    if (now >= end) break;
    if (target) {
      for (const auto& s : samples_.window_since(last_judged_ns + 1)) {
        if (s.t_ns < t0 || s.t_ns > end) continue;
        judged.add(s.acc_mps2, s.gyro_radps);
        last_judged_ns = s.t_ns;
      }
      // The dwell ends at the last sample judged, so the step's mean is of exactly the samples
      // that reached the target.
      if (dwell_target_reached(*target, judged, static_cast<double>(last_judged_ns - t0) * 1e-9,
                               white)) {
        end = last_judged_ns;
        break;
      }
    }
    // Sleep a poll interval, or to the end of the dwell (then one last read): never spin.
    const int64_t poll_ns = int64_t{std::max(1, config_.table.poll_interval_ms)} * 1'000'000;
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min(poll_ns, end - now)));
  }
  t1 = end;
  // A spin is stopped at once: every further degree is travel the plan did not allow for.
  if (stop_at_end) {
    watch_all(Motion::braking);
    if (auto ok = table_.stop_all(); !ok) {
      samples_.take_recording();
      return Halt{SessionState::failed, "stop after rate step: " + ok.error().message};
    }
  }
  // Samples reach the buffer a little after their stamps (a serial line is drained every
  // imu.read_interval_ms, a loaded host adds scheduling delay): wait until one stamped at or
  // after t1 is in, or half a second at most (a stall is then judged by the count below).
  const int64_t wait_until = t1 + 500'000'000;
  while (samples_.last_sample_t_ns() < t1 && monotonic_now_ns() < wait_until)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  auto all = samples_.take_recording();
  samples.clear();
  for (const auto& s : all)
    if (s.t_ns >= t0 && s.t_ns <= t1) samples.push_back(s);
  if (samples.size() < 2)
    return Halt{SessionState::failed, "IMU stalled: no samples during the dwell"};
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::wait_confirm(const std::string& prompt) {
  prompt_ = prompt;
  const int seen = control_.confirms;
  publish(SessionState::waiting);
  drivers::TableState state;
  while (control_.confirms == seen) {
    if (auto h = poll(state)) return h;
    sleep_poll();
  }
  prompt_.clear();
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::stop_and_wait_still() {
  watch_all(Motion::braking);
  if (auto ok = table_.stop_all(); !ok)
    return Halt{SessionState::failed, "stop after rate step: " + ok.error().message};
  drivers::TableState state;
  std::vector<double> previous;
  const int64_t deadline =
      monotonic_now_ns() + static_cast<int64_t>(config_.table.move_timeout_s * 1e9);
  for (;;) {
    sleep_poll();
    if (auto h = poll(state)) return h;
    bool still = !previous.empty();
    for (size_t i = 0; still && i < encoder_deg_.size(); ++i)
      still = std::abs(encoder_deg_[i] - previous[i]) <= options_.encoder_stable_deg;
    if (still) break;
    previous = encoder_deg_;
    if (monotonic_now_ns() > deadline)
      return Halt{SessionState::failed, "table did not stop after the rate step"};
  }
  watch_all(Motion::still);
  commanded_deg_ = encoder_deg_;
  return std::nullopt;
}

SessionRunner::MaybeHalt SessionRunner::run_step(int index, const ProgramStep& step,
                                                 calibration::Position& p,
                                                 std::vector<drivers::ImuSample>& samples) {
  const size_t n_axes = config_.table.axes.size();
  // Travel planning's absolute targets (plan_travel_from_here filled them for every step left).
  const std::vector<std::optional<double>>& target = step.target_deg;

  std::vector<std::vector<double>> reads;
  int64_t t0 = 0, t1 = 0;
  double duration_s = step.dwell_s;
  if (step.kind == ProgramStep::Kind::prompt_step) {
    if (auto h = move_to(target)) return h;
    if (auto h = wait_confirm(step.prompt)) return h;
    if (auto h = settle(step.settle_s, true)) return h;
  } else {
    if (auto h = move_to(target)) return h;
    if (step.kind == ProgramStep::Kind::rate_step) {
      if (auto h = spin(step.rate_axis, step.rate_dps)) return h;
      duration_s = step.revolutions * 360.0 / std::abs(step.rate_dps);
    }
    if (auto h = settle(step.settle_s, step.kind == ProgramStep::Kind::static_step)) return h;
  }
  if (auto h = acquire(duration_s, step.kind == ProgramStep::Kind::rate_step, step.dwell_target,
                       reads, samples, t0, t1))
    return h;

  // Encoder angles: the mean of the reads during the dwell; on a rate step the spinning axis
  // takes its first read (the attitude at the step's start, docs/formats.md).
  std::vector<double> enc(n_axes), cmd = commanded_deg_;
  for (size_t a = 0; a < n_axes; ++a) {
    std::vector<double> r;
    r.reserve(reads.size());
    for (const auto& row : reads) r.push_back(row[a]);
    enc[a] = mean_angle_deg(r);
  }
  p = calibration::Position{};
  p.index = index;
  const calibration::StandChain chain = chain_.with_mount(step.mount_ek_deg);
  if (step.kind == ProgramStep::Kind::rate_step) {
    const auto ax = static_cast<size_t>(step.rate_axis);
    enc[ax] = reads.front()[ax];
    if (!(ax < step.angles_deg.size() && step.angles_deg[ax])) cmd[ax] = enc[ax];
    p.kind = calibration::StepKind::rate_step;
    p.rate_body_radps = chain.spin_axis_body(enc, step.rate_axis) * (step.rate_dps * kDegToRad);
  }
  for (size_t a = 0; a < n_axes; ++a) {
    p.cmd_deg[config_.table.axes[a].name] = cmd[a];
    p.enc_deg[config_.table.axes[a].name] = enc[a];
  }
  const Moments m = moments(samples, 0, samples.size());
  p.t_start_s = static_cast<double>(t0) * 1e-9;
  p.t_end_s = static_cast<double>(t1) * 1e-9;
  p.samples = static_cast<int>(m.n);
  p.acc_mean_mps2 = m.acc_mean;
  p.gyro_mean_radps = m.gyro_mean;
  p.acc_std_mps2 = m.acc_sd;
  p.gyro_std_radps = m.gyro_sd;
  if (step.kind == ProgramStep::Kind::prompt_step) {
    const Eigen::Matrix3d A = attitude_from_measurement(chain.dcm(enc), m.acc_mean);
    p.q_encoder = calibration::quaternion_from_dcm(A);
    p.q_commanded = p.q_encoder;
  } else {
    p.q_encoder = chain.attitude(enc);
    p.q_commanded = chain.attitude(cmd);
  }
  if (step.kind == ProgramStep::Kind::rate_step) {
    if (auto h = stop_and_wait_still()) return h;
  }
  return std::nullopt;
}

// record.json's header: the session's identity, now as its end, and how far it got.
RecordInfo SessionRunner::record_info(std::string outcome, std::string reason) const {
  return RecordInfo{job_.id,
                    job_.dut,
                    job_.label,
                    job_.station,
                    job_.config_sha256,
                    job_.program.name,
                    job_.started_utc,
                    utc_now_iso(),
                    std::move(outcome),
                    std::move(reason),
                    static_cast<int>(job_.finished.size()),
                    static_cast<int>(job_.program.steps.size())};
}

SessionState SessionRunner::finish(const Halt& halt) {
  if (halt.state != SessionState::done) stop_table(halt.reason);
  std::optional<std::string> unwritten;
  if (halt.state == SessionState::failed || halt.state == SessionState::aborted) {
    const auto record = make_record(
        record_info(halt.state == SessionState::aborted ? "aborted" : "error", halt.reason),
        nullptr);
    if (auto ok = job_.dir.write_json("record.json", record); !ok) {
      spdlog::error("session {}: {} (kept, written when the disk allows)", job_.id,
                    ok.error().message);
      unwritten = SessionDir::json_text(record);
    }
  }
  if (halt.state != SessionState::done)
    spdlog::warn("session {}: {}: {}", job_.id, to_string(halt.state), halt.reason);
  publish(halt.state, halt.state == SessionState::done ? "" : halt.reason, std::move(unwritten));
  return halt.state;
}

std::vector<bool> SessionRunner::skip_mask() const {
  std::vector<bool> mask(job_.program.steps.size(), false);
  if (!live_) return mask;
  const TriadProgress acc{job_.program.calibrate_accelerometer, live_->has_accelerometer_targets(),
                          live_->accelerometer_met()};
  const TriadProgress gyro{job_.program.calibrate_gyroscope, live_->has_gyroscope_targets(),
                           live_->gyroscope_met()};
  for (size_t i = 0; i < mask.size(); ++i)
    mask[i] = skip_step(step_triads(job_.program.steps[i], job_.program.calibrate_accelerometer,
                                    job_.program.calibrate_gyroscope),
                        acc, gyro);
  return mask;
}

double SessionRunner::eta_s() const {
  return estimate_remaining_s(job_.program, current_step_, encoder_deg_, config_.table,
                              skip_mask());
}

SessionRunner::MaybeHalt SessionRunner::run_steps(bool& stopped_early) {
  const std::vector<std::string> names = chain_.axis_names();
  for (size_t i = static_cast<size_t>(next_step_index(job_.finished));
       i < job_.program.steps.size(); ++i) {
    current_step_ = static_cast<int>(i);
    // Asked before every step, not once: a triad meets its targets after some step, and the
    // other triad's steps still run (session/stop_rule.hpp).
    if (skip_mask()[i]) continue;
    calibration::Position p;
    std::vector<drivers::ImuSample> samples;
    if (auto h = run_step(static_cast<int>(i), job_.program.steps[i], p, samples)) return h;
    auto all = job_.finished;
    all.push_back(p);
    if (auto ok = job_.dir.write_step(static_cast<int>(i), samples, all, names); !ok)
      return Halt{SessionState::failed, "storage: " + ok.error().message};
    job_.finished = std::move(all);
    add_to_live(p);
    current_step_ = static_cast<int>(i) + 1;
    SessionUpdate u = update(SessionState::acquiring);
    u.eta_s = eta_s();
    u.step_row = step_summary(p);
    publish_(u);
  }
  current_step_ = static_cast<int>(job_.program.steps.size());
  // Every plan step without a row was skipped, by this run or by the one a resume continues.
  std::vector<bool> taken(job_.program.steps.size(), false);
  for (const auto& p : job_.finished)
    if (p.index >= 0 && static_cast<size_t>(p.index) < taken.size())
      taken[static_cast<size_t>(p.index)] = true;
  skipped_.clear();
  for (size_t i = 0; i < taken.size(); ++i)
    if (!taken[i]) skipped_.push_back(static_cast<int>(i));
  stopped_early = !skipped_.empty();
  return std::nullopt;
}

nlohmann::json SessionRunner::early_stop_json() const {
  const int taken = static_cast<int>(job_.finished.size());
  std::string met;
  if (live_ && live_->has_accelerometer_targets() && live_->accelerometer_met())
    met = "accelerometer";
  if (live_ && live_->has_gyroscope_targets() && live_->gyroscope_met())
    met += std::string(met.empty() ? "" : " and ") + "gyroscope";
  nlohmann::json j = {{"after_steps", taken},
                      {"steps_skipped", static_cast<int>(skipped_.size())},
                      {"skipped", skipped_},
                      {"reason", "every live " + (met.empty() ? std::string("targeted") : met) +
                                     " sigma is below its [stop_early] target"},
                      {"targets", live_json_.value("targets", nlohmann::json::object())}};
  if (live_json_.contains("gyroscope_targets"))
    j["gyroscope_targets"] = live_json_["gyroscope_targets"];
  return j;
}

SessionRunner::MaybeHalt SessionRunner::solve_and_record(const nlohmann::json& early) {
  SolvedSession solved;
  try {
    solved = solve_session(job_.finished, job_.program, config_.site);
  } catch (const std::exception& e) {
    return Halt{SessionState::failed, std::string("solve: ") + e.what()};
  }
  const RecordInfo info = record_info(solved.pass ? "pass" : "fail", solved.reason);
  if (!live_json_.is_null()) solved.result["live"] = live_json_;
  if (!early.is_null()) solved.result["stopped_early"] = early;
  if (auto ok = job_.dir.write_json("result.json", solved.result); !ok)
    return Halt{SessionState::failed, "storage: " + ok.error().message};
  auto record = make_record(info, solved.parameters);
  if (!early.is_null()) record["stopped_early"] = early;
  if (auto ok = job_.dir.write_json("record.json", record); !ok)
    return Halt{SessionState::failed, "storage: " + ok.error().message};
  SessionUpdate u = update(SessionState::done);
  u.summary = nlohmann::json{{"outcome", info.outcome}, {"reason", info.reason}};
  if (!early.is_null()) (*u.summary)["stopped_early"] = early;
  u.ended_utc = info.ended_utc;
  publish_(u);
  return std::nullopt;
}

SessionState SessionRunner::run(SessionJob job) {
  job_ = std::move(job);
  prompt_.clear();
  consecutive_read_errors_ = 0;
  live_json_ = nullptr;
  live_.reset();
  skipped_.clear();
  current_step_ = next_step_index(job_.finished);
  try {
    if (job_.program.calibrate_accelerometer || job_.program.calibrate_gyroscope) {
      live_.emplace(config_, job_.program.stop_early, job_.program.calibrate_accelerometer,
                    job_.program.calibrate_gyroscope, job_.program.stop_early_gyroscope);
      for (const auto& p : job_.finished) add_to_live(p);  // a resumed session: the rows on disk
    }
    if (auto h = preflight()) return finish(*h);
    bool stopped_early = false;
    if (auto h = run_steps(stopped_early)) return finish(*h);
    nlohmann::json early;  // null unless the session stopped early
    if (stopped_early) {
      early = early_stop_json();
      spdlog::info("session {}: stopped early: {} of {} steps taken, {} skipped", job_.id,
                   job_.finished.size(), job_.program.steps.size(), skipped_.size());
    }
    if (auto h = check_flags()) return finish(*h);
    publish(SessionState::solving);
    if (auto h = solve_and_record(early)) return finish(*h);
    return SessionState::done;
  } catch (const std::exception& e) {
    // Nothing below should throw; if it does, the table still stops.
    return finish(Halt{SessionState::failed, std::string("internal error: ") + e.what()});
  }
}

}  // namespace calstand::daemon
