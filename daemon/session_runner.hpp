#pragma once
// SessionRunner: executes one session's steps on the table thread (the thread that owns the
// TableDriver), from its first unfinished step to the end, and never throws.
//
// For each step: check soft limits and the interlock, command the move (or the spin), wait for
// in_position (move_timeout_s), settle (at least settle_s, then encoder stable and the IMU's
// window means steady), acquire for the dwell (whole revolutions on a rate step) while reading
// the encoders, then write the step durably before the next move. Prompt steps wait for
// confirm. After each finished step the live accelerometer estimate (live_estimate.hpp) takes
// the step and goes out with every later update; a plan's [stop_early] skips the steps of a
// triad whose live estimate meets its targets (session/stop_rule.hpp: order-aware, no triad is
// starved) and ends the session (`done`, "stopped_early" in result.json and record.json) once
// no step is left to run. With dwell_target a static step's dwell ends once its mean's sigma
// reaches the target (session/adaptive_dwell.hpp), at the latest after dwell_s; positions.csv
// records the dwell taken (t_start, t_end, samples). At the end: solve the steps taken, judge,
// write result.json and record.json.
// Every wait polls the table at poll_interval_ms and checks abort, interrupt (SIGTERM), the
// fault bits, the interlock, the table link, the IMU stream and the travel guard; any of
// them stops the table (stop_all) before the session leaves the step. The heartbeat has its
// own thread (HeartbeatKeeper); a fault that comes with the heartbeat missing for longer than
// the drive's watchdog time, or with the drive's watchdog bit, says so.
//
// Travel: at the start the steps still to run are planned again (planning/travel_plan.hpp)
// from the angles the encoders read, and each move goes to the planned absolute angle
// (continuous axes: the equivalent nearest to where the axis is). The travel guard watches
// every limited axis that moves or spins: from its encoder's rate it predicts where the axis
// would stop if commanded now (the reaction time of two polls plus braking at max_accel_dps2)
// and stops the table before that passes a soft limit; the session then fails naming the
// axis. A move heading for its (checked) target is left to the drive; one that heads
// elsewhere or overshoots is judged like a spin. On a rate step the table is commanded to stop
// as soon as the revolutions are recorded.
// Updates go out through `publish` (the caller posts them to the io_context).

#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "calibration/position.hpp"
#include "calibration/stand_chain.hpp"
#include "config/stand_config.hpp"
#include "daemon/sample_buffer.hpp"
#include "daemon/session_control.hpp"
#include "drivers/table_driver.hpp"
#include "session/live_estimate.hpp"
#include "session/session_result.hpp"
#include "session/step_program.hpp"
#include "storage/session_dir.hpp"

namespace calstand::daemon {

class HeartbeatKeeper;

struct RunnerOptions {
  double imu_stall_s = 2.0;              // no sample for this long → stop, fail
  double encoder_stable_deg = 0.01;      // change between two polls that counts as still
  double imu_window_s = 0.5;             // window judged for IMU settling
  double settle_extra_timeout_s = 30.0;  // beyond settle_s before the step fails as unsettled
  int max_consecutive_read_errors = 3;   // a single failed read is retried; this many = link lost
};

struct SessionJob {
  std::string id, dut, label, station, config_sha256;
  std::string started_utc;  // kept across resume
  StepProgram program;
  calibration::Positions finished;  // steps already on disk (resume)
  SessionDir dir{""};
};

// An update about `job` in `state`, with what every update carries (id, step counts, start).
SessionUpdate session_update(const SessionJob& job, SessionState state);

class SessionRunner {
 public:
  using Publish = std::function<void(const SessionUpdate&)>;
  using PublishTable = std::function<void(const TableSnapshot&)>;

  SessionRunner(const config::StandConfig& config, const calibration::StandChain& chain,
                drivers::TableDriver& table, SampleBuffer& samples, SessionControl& control,
                Publish publish, PublishTable publish_table, RunnerOptions options = {},
                const HeartbeatKeeper* heartbeat = nullptr);

  // Runs to a terminal state and returns it. Never throws.
  SessionState run(SessionJob job);

 private:
  struct Halt {
    SessionState state;
    std::string reason;
  };
  using MaybeHalt = std::optional<Halt>;

  MaybeHalt preflight();
  // The program's steps from the first not on disk; stopped_early when the live estimate met
  // its [stop_early] targets first.
  MaybeHalt run_steps(bool& stopped_early);
  // What record.json and result.json say about an early stop.
  nlohmann::json early_stop_json() const;
  RecordInfo record_info(std::string outcome, std::string reason) const;
  // Solves, writes result.json and record.json, and publishes done (`early`: null or the stop).
  MaybeHalt solve_and_record(const nlohmann::json& early);
  MaybeHalt run_step(int index, const ProgramStep& step, calibration::Position& p,
                     std::vector<drivers::ImuSample>& samples);
  MaybeHalt move_to(const std::vector<std::optional<double>>& target_deg);
  MaybeHalt spin(int axis, double rate_dps);
  MaybeHalt settle(double settle_s, bool encoders_still);
  // duration_s: the dwell, or with `target` the longest dwell (adaptive, adaptive_dwell.hpp).
  MaybeHalt acquire(double duration_s, bool stop_at_end,
                    const std::optional<plans::DwellTarget>& target,
                    std::vector<std::vector<double>>& encoder_reads,
                    std::vector<drivers::ImuSample>& samples, int64_t& t0, int64_t& t1);
  MaybeHalt wait_confirm(const std::string& prompt);
  MaybeHalt stop_and_wait_still();
  // One poll: heartbeat, read, safety checks. `state` is filled on success.
  MaybeHalt poll(drivers::TableState& state);
  MaybeHalt check_flags();
  MaybeHalt check_axes(const drivers::TableState& state);
  MaybeHalt guard(const drivers::TableState& state, int64_t t_ns);
  MaybeHalt plan_travel_from_here();
  std::string fault_reason(size_t axis, const drivers::AxisState& s) const;
  void sleep_poll();
  Result<void> command_with_retry(const std::function<Result<void>()>& command);
  void stop_table(const std::string& why);
  void publish(SessionState state, const std::string& error = {},
               std::optional<std::string> unwritten_record = std::nullopt);
  double eta_s() const;  // from current_step_, skipping what the stop rule skips now
  // Per plan step, whether the stop rule (session/stop_rule.hpp) skips it now.
  std::vector<bool> skip_mask() const;
  SessionUpdate update(SessionState state) const;  // session_update plus the live estimate
  SessionState finish(const Halt& halt);
  void add_to_live(const calibration::Position& p);

  const config::StandConfig& config_;
  const calibration::StandChain& chain_;
  drivers::TableDriver& table_;
  SampleBuffer& samples_;
  SessionControl& control_;
  Publish publish_;
  PublishTable publish_table_;
  RunnerOptions options_;

  // What the travel guard knows of each axis: what it was told to do, and its last read.
  enum class Motion { still, moving, spinning, braking };
  struct AxisWatch {
    Motion mode = Motion::still;
    double from_deg = 0.0, target_deg = 0.0;  // moving
    double rate_dps = 0.0;                    // spinning
    // The encoder's recent reads (t_ns, deg), for a rate over a baseline long enough that the
    // scheduling jitter of two reads does not count (docs/stand.md "The runtime guard").
    std::deque<std::pair<int64_t, double>> reads;
    void set(Motion m) {
      mode = m;
      reads.clear();
    }
  };
  void watch_all(Motion mode);

  const HeartbeatKeeper* heartbeat_;
  SessionJob job_;
  std::vector<AxisWatch> watch_;
  std::vector<double> commanded_deg_;  // last commanded angle per axis
  std::vector<double> encoder_deg_;    // last read
  int consecutive_read_errors_ = 0;
  std::string prompt_;
  TableSnapshot table_snapshot_;
  std::optional<LiveEstimate> live_;
  nlohmann::json live_json_;  // live_->to_json() after the last step added
  int current_step_ = 0;      // the plan step running or next
  std::vector<int> skipped_;  // plan steps the stop rule skipped, in order
};

// Seconds the rest of the program (from step `next`) should take on this stand, moving to the
// planned targets at each axis's max_rate_dps and max_accel_dps2 from `from_deg`, spins with
// their spin-up and braking; prompt steps count only their move, settle and dwell (a dwell
// with dwell_target its longest). Steps marked in `skipped` are not counted.
double estimate_remaining_s(const StepProgram& program, int next,
                            const std::vector<double>& from_deg, const config::TableConfig& table,
                            const std::vector<bool>& skipped = {});

// The plan step after the last one on disk (an early stop may have skipped some before it).
int next_step_index(const calibration::Positions& finished);

}  // namespace calstand::daemon
