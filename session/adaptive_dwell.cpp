#include "session/adaptive_dwell.hpp"

#include <algorithm>
#include <cmath>

namespace calstand::daemon {

void DwellMoments::add(const Eigen::Vector3d& acc_mps2, const Eigen::Vector3d& gyro_radps) {
  ++n_;
  const double w = 1.0 / n_;
  const Eigen::Vector3d da = acc_mps2 - acc_mean_, dg = gyro_radps - gyro_mean_;
  acc_mean_ += da * w;
  gyro_mean_ += dg * w;
  acc_m2_ += da.cwiseProduct(acc_mps2 - acc_mean_);
  gyro_m2_ += dg.cwiseProduct(gyro_radps - gyro_mean_);
}

Eigen::Vector3d DwellMoments::acc_sigma_of_mean() const {
  if (n_ < 2) return Eigen::Vector3d::Zero();
  return (acc_m2_ / ((n_ - 1.0) * n_)).cwiseSqrt();
}

Eigen::Vector3d DwellMoments::gyro_sigma_of_mean() const {
  if (n_ < 2) return Eigen::Vector3d::Zero();
  return (gyro_m2_ / ((n_ - 1.0) * n_)).cwiseSqrt();
}

bool dwell_target_reached(const plans::DwellTarget& target, const DwellMoments& m, double elapsed_s,
                          const WhiteDensities& white) {
  if (!(elapsed_s > 0.0) || elapsed_s < target.min_s || m.n() < plans::kMinDwellSamples)
    return false;
  const auto below = [&](const Eigen::Vector3d& scatter, double density, double t) {
    const double model = density / std::sqrt(elapsed_s);
    return scatter.maxCoeff() <= t && model <= t;
  };
  if (target.acc_mps2 && !below(m.acc_sigma_of_mean(), white.acc_mps2_per_rthz, *target.acc_mps2))
    return false;
  if (target.gyro_radps &&
      !below(m.gyro_sigma_of_mean(), white.gyro_radps_per_rthz, *target.gyro_radps))
    return false;
  return target.acc_mps2 || target.gyro_radps;
}

}  // namespace calstand::daemon
