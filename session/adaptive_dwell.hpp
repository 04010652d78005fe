#pragma once
// Adaptive dwell (plan key dwell_target, docs/plans.md "Adaptive dwell"): when a static or
// prompt step has averaged enough. Pure: the runner feeds the samples of the dwell as they come
// and asks after every poll.
//
// The 1σ of the step's mean, per axis, is the larger of the sample scatter sd/√n (what this
// dwell shows) and N/√T ([imu.noise] density N, T the dwell so far; 0 without [imu.noise]) —
// the live estimate's rule (live_estimate.hpp), so a density stated above the sensor's white
// noise lengthens the dwell rather than letting the scatter shorten it. The step ends once that
// is at most the target on every axis of every triad with a target, after at least min_s and
// plans::kMinDwellSamples samples. Both are white-noise models: a real IMU's bias instability
// and random walk make the true sigma of a long mean larger than sd/√n (its Allan deviation at
// τ = T lies above the white-noise line), so a target below the Allan floor is met on paper
// only; the runner bounds every dwell by dwell_s whatever the scatter says.

#include <Eigen/Core>

#include "planning/plan.hpp"

namespace calstand::daemon {

// Running mean and scatter of a dwell's samples (Welford: no cancellation on a 9.8 m/s² mean).
class DwellMoments {
 public:
  void add(const Eigen::Vector3d& acc_mps2, const Eigen::Vector3d& gyro_radps);
  int n() const { return n_; }
  // 1σ of the mean, per axis: sd/√n with sd from n − 1 degrees of freedom; zero below 2.
  Eigen::Vector3d acc_sigma_of_mean() const;
  Eigen::Vector3d gyro_sigma_of_mean() const;

 private:
  int n_ = 0;
  Eigen::Vector3d acc_mean_ = Eigen::Vector3d::Zero(), gyro_mean_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_m2_ = Eigen::Vector3d::Zero(), gyro_m2_ = Eigen::Vector3d::Zero();
};

struct WhiteDensities {
  double acc_mps2_per_rthz = 0.0;  // [imu.noise]; 0: the scatter alone
  double gyro_radps_per_rthz = 0.0;
};

// Whether a dwell of elapsed_s with these moments has reached the target (above).
bool dwell_target_reached(const plans::DwellTarget& target, const DwellMoments& m, double elapsed_s,
                          const WhiteDensities& white);

}  // namespace calstand::daemon
