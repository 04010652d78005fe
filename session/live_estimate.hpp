#pragma once
// LiveEstimate: the accelerometer estimate a running session shows after every finished step
// (docs/noise-and-ekf.md; issue 7 item 5), from the sequential Kalman filter of calibration/noise/
// (ekf_calibrator.hpp). Owned by the session's SessionRunner on the table thread; what leaves
// it is the immutable JSON of to_json(), posted with the SessionUpdate.
//
// Input per step: the step's mean specific force (positions.csv's acc_x..z), so a resumed
// session rebuilds exactly the same filter from the rows on disk. Rate steps (the table's
// centripetal terms) and noise recordings (record = "allan") are not added.
// Noise of a step mean, per axis: the larger of N²/T ([imu.noise] acc_density_mps2_per_rthz =
// N, T the dwell) and the step's own sample scatter sd²/n; without [imu.noise] the scatter
// alone. Both assume white noise
// over the dwell, as the batch solver's per-step weights do; the bias instability / random walk
// states of the filter stay off because standd.toml names no such terms (docs/noise-and-ekf.md).
// Gravity: the site's (config [site]), |f| of every static step.
//
// Gyroscope (issue 12): after every rate step, the finished rows so far re-solved by the
// calibration core's nonlinear scalar solver with encoder angles (calibration/calibrate.hpp),
// the session's final solve on fewer rows, so its sigma is the solver's covariance with the
// noise the rows state (or their residual variance), not a filter's guess; shown once the
// gyroscope reaches rank 9 (docs/noise-and-ekf.md, "The live gyroscope estimate").
//
// Early stop ([stop_early] of the plan): accelerometer_met() once the filter has information on
// all 9 parameters (rank 9: the prior alone never counts) and every sigma with a target is below
// it; gyroscope_met() once the last re-solve reached rank 9 with every targeted sigma below its
// target. Which steps that skips is session/stop_rule.hpp's.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibration/noise/ekf_calibrator.hpp"
#include "calibration/position.hpp"
#include "calibration/reference.hpp"
#include "config/stand_config.hpp"
#include "session/step_program.hpp"

namespace calstand::daemon {

class LiveEstimate {
 public:
  // targets, gyro_targets: the plan's [stop_early] 1σ targets (SI) of each triad; nullopt or
  // none set: that triad never counts as met.
  LiveEstimate(const config::StandConfig& config, const std::optional<plans::TriadLimits>& targets,
               bool accelerometer = true, bool gyroscope = false,
               const std::optional<plans::TriadLimits>& gyro_targets = std::nullopt);

  // Adds a finished step: a static or prompt step to the accelerometer filter, a rate step (with
  // `gyroscope`) to the re-solve. Returns false, and leaves the estimate as it was, for a step
  // neither takes (logged by the caller).
  bool add(const calibration::Position& p, std::string* why_not = nullptr);

  int steps() const { return ekf_ ? ekf_->steps() : 0; }
  bool has_accelerometer_targets() const { return !targets_json_.is_null(); }
  bool has_gyroscope_targets() const { return !gyro_targets_json_.is_null(); }
  bool accelerometer_met() const;
  bool gyroscope_met() const;
  // {"steps", "accelerometer": {result.json's triad keys}, "targets", "worst": {parameter,
  //  sigma, target, ratio}, "targets_met", "gyroscope": {the same triad keys},
  //  "gyroscope_steps" (rate steps so far), "gyroscope_method": "nonlinear",
  //  "gyroscope_targets", "gyroscope_worst", "gyroscope_targets_met"}; null before the first
  //  step; "accelerometer" and "gyroscope" each only once there is an estimate, the target keys
  //  only for a triad with targets (the accelerometer's keep their names from before the
  //  gyroscope had any).
  nlohmann::json to_json() const;

 private:
  noise::EkfOptions options_;
  double white_ = 0.0;           // m/s²/√Hz, 0: sample scatter
  nlohmann::json targets_json_;  // the targets set, by group name; null: none
  calibration::Vector9d target_vec_ = calibration::Vector9d::Zero();
  std::optional<noise::AccelerometerEkf> ekf_;
  bool accelerometer_ = true, gyroscope_ = false;
  calibration::Site site_;
  calibration::Positions rows_;  // every row added (the re-solve's input)
  int rate_steps_ = 0;
  nlohmann::json gyro_json_;  // the last re-solve at rank 9; null: none yet
  calibration::Vector9d gyro_sigma_ = calibration::Vector9d::Zero();  // of gyro_json_
  nlohmann::json gyro_targets_json_;
  calibration::Vector9d gyro_target_vec_ = calibration::Vector9d::Zero();

  bool add_static(const calibration::Position& p, std::string* why_not);
  void resolve_gyroscope();
};

}  // namespace calstand::daemon
