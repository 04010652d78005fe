#include "calibration/observations.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calstand::calibration {

namespace {

std::optional<Eigen::Matrix3d> mean_covariance(const std::optional<Eigen::Vector3d>& std_dev,
                                               int samples) {
  if (!std_dev || samples <= 0) return std::nullopt;
  return Eigen::Matrix3d(std_dev->cwiseAbs2().asDiagonal()) / samples;
}

}  // namespace

namespace {

bool resolves(const Observation& o) {
  return o.cov_y && std::sqrt(o.cov_y->trace() / 3.0) <= kResolvedFraction * o.x.norm();
}

bool states_noise(const Observation& o) { return o.cov_y && o.cov_y->trace() > 0.0; }

}  // namespace

std::vector<Observation> scalar_fit_rows(std::vector<Observation> rows, Triad triad) {
  const bool gyro = triad == Triad::gyroscope;
  const bool any_rate = std::any_of(
      rows.begin(), rows.end(), [](const Observation& o) { return o.kind == StepKind::rate_step; });
  const auto static_gyro_next_to_rate = [&](const Observation& o) {
    return gyro && any_rate && o.kind == StepKind::static_step;
  };
  std::erase_if(rows,
                [&](const Observation& o) { return static_gyro_next_to_rate(o) && !o.cov_y; });
  const bool all_stated = !rows.empty() && std::all_of(rows.begin(), rows.end(), states_noise);
  if (all_stated) {
    for (auto& o : rows)
      if (!resolves(o)) o.residual = NormResidual::squared;
  } else {
    std::erase_if(
        rows, [&](const Observation& o) { return static_gyro_next_to_rate(o) && !resolves(o); });
  }
  return rows;
}

TriadRows build_observations(const Positions& positions, const SolveOptions& options, Triad triad,
                             bool for_scalar_fit) {
  TriadRows out;
  const bool gyro = triad == Triad::gyroscope;
  if (gyro && !options.latitude_known) {
    out.reason = "no latitude: the Earth-rate reference needs the site latitude (--latitude)";
    return out;
  }
  const double g = site_gravity_mps2(options.site);
  const double lat = options.site.latitude_deg;
  const Eigen::Vector3d up_g(0.0, 0.0, g);
  const Eigen::Vector3d earth = earth_rate_enu_radps(lat);

  std::vector<Observation> rows;
  rows.reserve(positions.size());
  for (const auto& p : positions) {
    if (!(gyro ? p.has_gyro : p.has_acc)) continue;
    if (!gyro && p.kind == StepKind::rate_step) continue;
    const Eigen::Matrix3d A_enc = dcm_from_quaternion(p.q_encoder);
    Eigen::Matrix3d A = A_enc;
    Eigen::Vector3d rate = p.rate_body_radps;
    if (options.angles == AttitudeSource::commanded) {
      if (!p.q_commanded)
        throw std::invalid_argument("position " + std::to_string(p.index) +
                                    " has no commanded attitude (qw_cmd…qz_cmd)");
      A = dcm_from_quaternion(*p.q_commanded);
      rate = A * A_enc.transpose() * p.rate_body_radps;
    }
    Observation& o = rows.emplace_back();
    o.position_index = p.index;
    o.kind = p.kind;
    if (!gyro) {
      o.y = p.acc_mean_mps2;
      o.x = A * up_g;
      o.cov_y = mean_covariance(p.acc_std_mps2, p.samples);
    } else {
      o.y = p.gyro_mean_radps;
      o.x =
          p.kind == StepKind::rate_step ? rate_step_reference_body_radps(A, rate, lat) : A * earth;
      o.cov_y = mean_covariance(p.gyro_std_radps, p.samples);
    }
  }
  if (for_scalar_fit) rows = scalar_fit_rows(std::move(rows), triad);
  if (rows.empty())
    out.reason =
        gyro ? "no gyroscope rows: neither rate steps nor static rows that resolve Earth rate"
             : "no static rows for the accelerometer";
  out.rows = std::move(rows);
  return out;
}

bool noise_stated(const std::vector<Observation>& rows) {
  if (rows.empty()) return false;
  for (const auto& o : rows)
    if (!o.cov_y || o.cov_y->trace() <= 0.0) return false;
  return true;
}

}  // namespace calstand::calibration
