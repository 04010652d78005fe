#include "calibration/reference.hpp"

#include <cmath>

#include "calibration/attitude.hpp"

namespace calstand::calibration {

double normal_gravity_mps2(double latitude_deg, double height_m) {
  // WGS-84 constants (NIMA TR8350.2, §4).
  constexpr double gamma_e = 9.7803253359;   // normal gravity at the equator, m/s²
  constexpr double k = 0.00193185265241;     // Somigliana's constant
  constexpr double e2 = 0.00669437999013;    // first eccentricity squared
  constexpr double a = 6378137.0;            // semi-major axis, m
  constexpr double f = 1.0 / 298.257223563;  // flattening
  constexpr double m = 0.00344978650684;     // ω²a²b/GM
  const double s2 = std::pow(std::sin(latitude_deg * kDegToRad), 2);
  const double gamma = gamma_e * (1.0 + k * s2) / std::sqrt(1.0 - e2 * s2);
  const double h = height_m;
  return gamma * (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * h + 3.0 * h * h / (a * a));
}

double site_gravity_mps2(const Site& site) {
  return site.gravity_mps2 ? *site.gravity_mps2
                           : normal_gravity_mps2(site.latitude_deg, site.height_m);
}

Eigen::Vector3d earth_rate_enu_radps(double latitude_deg) {
  const double phi = latitude_deg * kDegToRad;
  return {0.0, kEarthRate_radps * std::cos(phi), kEarthRate_radps * std::sin(phi)};
}

Eigen::Vector3d rate_step_reference_body_radps(const Eigen::Matrix3d& A,
                                               const Eigen::Vector3d& spin_body_radps,
                                               double latitude_deg) {
  const double r = spin_body_radps.norm();
  if (r == 0.0) return A * earth_rate_enu_radps(latitude_deg);
  const Eigen::Vector3d n_body = spin_body_radps / r;
  const Eigen::Vector3d n_enu = A.transpose() * n_body;
  return (r + earth_rate_enu_radps(latitude_deg).dot(n_enu)) * n_body;
}

}  // namespace calstand::calibration
