#include "session/live_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "calibration/calibrate.hpp"
#include "calibration/reference.hpp"
#include "formats/result_json.hpp"

namespace calstand::daemon {

LiveEstimate::LiveEstimate(const config::StandConfig& config,
                           const std::optional<plans::TriadLimits>& targets, bool accelerometer,
                           bool gyroscope, const std::optional<plans::TriadLimits>& gyro_targets)
    : accelerometer_(accelerometer), gyroscope_(gyroscope), site_(config.site) {
  options_.gravity_mps2 = calibration::site_gravity_mps2(config.site);
  options_.sample_rate_hz = 1.0;  // add_mean only: the rate is not used
  options_.shaping_states = false;
  if (config.imu.noise) white_ = config.imu.noise->acc_density_mps2_per_rthz;
  for (const LimitGroup& group : limit_groups(targets.value_or(plans::TriadLimits{}))) {
    if (!group.value) continue;
    targets_json_[std::string(group.name)] = *group.value;
    for (int i = group.first; i < group.end; ++i) target_vec_(i) = *group.value;
  }
  for (const LimitGroup& group : limit_groups(gyro_targets.value_or(plans::TriadLimits{}))) {
    if (!group.value) continue;
    gyro_targets_json_[std::string(group.name)] = *group.value;
    for (int i = group.first; i < group.end; ++i) gyro_target_vec_(i) = *group.value;
  }
}

namespace {

// The parameter furthest from its target (sigma / target), or null when none has a target.
nlohmann::json worst_of(const calibration::Vector9d& sigma, const calibration::Vector9d& target) {
  int worst = -1;
  double ratio = 0.0;
  for (int i = 0; i < 9; ++i)
    if (target(i) > 0.0 && (worst < 0 || sigma(i) / target(i) > ratio)) {
      ratio = sigma(i) / target(i);
      worst = i;
    }
  if (worst < 0) return nullptr;
  return {{"parameter", calibration::kParameterNames[static_cast<size_t>(worst)]},
          {"sigma", sigma(worst)},
          {"target", target(worst)},
          {"ratio", ratio}};
}

bool all_below(const calibration::Vector9d& sigma, const calibration::Vector9d& target) {
  for (int i = 0; i < 9; ++i)
    if (target(i) > 0.0 && !(sigma(i) < target(i))) return false;
  return true;
}

}  // namespace

bool LiveEstimate::add(const calibration::Position& p, std::string* why_not) {
  if (p.kind == calibration::StepKind::rate_step) {
    if (!gyroscope_) {
      if (why_not) *why_not = "rate step";
      return false;
    }
    rows_.push_back(p);
    ++rate_steps_;
    resolve_gyroscope();
    return true;
  }
  if (gyroscope_) rows_.push_back(p);  // the re-solve uses static rows by the solver's own rule
  if (!accelerometer_) {
    if (!gyroscope_ && why_not) *why_not = "the plan calibrates no triad";
    return gyroscope_;
  }
  return add_static(p, why_not);
}

// The session's final solve (session_result.cpp) on the rows so far; its gyroscope is shown
// from rank 9 on. A solve the core refuses keeps the last estimate.
void LiveEstimate::resolve_gyroscope() {
  calibration::SolveOptions opt;
  opt.method = calibration::Method::nonlinear;
  opt.angles = calibration::AttitudeSource::encoder;
  opt.site = site_;
  opt.latitude_known = true;
  try {
    const calibration::TriadEstimate g =
        calibration::calibrate_triad(rows_, opt, calibration::Triad::gyroscope);
    if (!g.identifiable || g.rank < 9) return;
    gyro_json_ = formats::triad_to_json(g);
    gyro_sigma_ = g.sigma;
    gyro_json_.erase("compensation");
    gyro_json_.erase("outlier_rows");
  } catch (const std::exception&) {
    return;
  }
}

bool LiveEstimate::add_static(const calibration::Position& p, std::string* why_not) {
  const double dwell = p.t_end_s - p.t_start_s;
  if (!(dwell > 0.0) || p.samples < 2) {
    if (why_not) *why_not = "no dwell";
    return false;
  }
  if (!(white_ > 0.0) && !p.acc_std_mps2) {
    if (why_not) *why_not = "no sample scatter and no [imu.noise]";
    return false;
  }
  // The larger of the stated model (N²/T) and what the step itself shows (sd²/n): a datasheet
  // density below the sensor's real noise must not make the live sigma (and an early stop)
  // optimistic; one above it (drift the scatter of one dwell does not show) is kept.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 3; ++j) {
    const double sd = p.acc_std_mps2 ? (*p.acc_std_mps2)(j) : 0.0;
    cov(j, j) = std::max(white_ * white_ / dwell, sd * sd / std::max(1, p.samples));
  }
  if (!ekf_) ekf_.emplace(options_);
  try {
    ekf_->add_mean(p.acc_mean_mps2, cov, options_.gravity_mps2, 0.5 * (p.t_start_s + p.t_end_s),
                   dwell);
  } catch (const std::invalid_argument& e) {
    if (why_not) *why_not = e.what();
    return false;
  }
  return true;
}

bool LiveEstimate::accelerometer_met() const {
  if (!ekf_ || targets_json_.is_null()) return false;
  return ekf_->estimate().rank == 9 && ekf_->sigma_below(target_vec_);
}

// gyro_json_ is set only by a re-solve at rank 9, so its sigmas are the data's, never a prior's.
bool LiveEstimate::gyroscope_met() const {
  if (gyro_json_.is_null() || gyro_targets_json_.is_null()) return false;
  return all_below(gyro_sigma_, gyro_target_vec_);
}

nlohmann::json LiveEstimate::to_json() const {
  const bool have_acc = ekf_ && ekf_->steps() > 0;
  if (!have_acc && gyro_json_.is_null()) return nullptr;
  nlohmann::json j = {{"steps", steps()}, {"method", "ekf"}};
  if (!gyro_json_.is_null()) {
    j["gyroscope"] = gyro_json_;
    j["gyroscope_steps"] = rate_steps_;
    j["gyroscope_method"] = "nonlinear";
  }
  if (!gyro_targets_json_.is_null()) {
    j["gyroscope_targets"] = gyro_targets_json_;
    if (!gyro_json_.is_null()) j["gyroscope_worst"] = worst_of(gyro_sigma_, gyro_target_vec_);
    j["gyroscope_targets_met"] = gyroscope_met();
  }
  if (!have_acc) return j;
  const calibration::TriadEstimate e = ekf_->estimate();
  nlohmann::json acc = formats::triad_to_json(e);
  acc.erase("compensation");
  acc.erase("outlier_rows");
  acc.erase("sigma_from_residuals");
  j["accelerometer"] = acc;
  if (!targets_json_.is_null()) {
    j["targets"] = targets_json_;
    if (auto w = worst_of(e.sigma, target_vec_); !w.is_null()) j["worst"] = w;
    j["targets_met"] = accelerometer_met();
  }
  return j;
}

}  // namespace calstand::daemon
