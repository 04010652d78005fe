#pragma once
// The known vectors the scalar method compares the measurements against (docs/calibration.md).
// Accelerometers measure specific force: at rest f_body = A · [0, 0, +g].
// Gyroscopes at rest measure Earth rate ω_body = A · [0, Ω cos φ, Ω sin φ].
// On a rate step of whole revolutions the mean rate is the table rate plus the Earth-rate
// component along the spin axis: the perpendicular part averages out over a revolution.

#include <Eigen/Core>
#include <optional>

namespace calstand::calibration {

constexpr double kEarthRate_radps = 7.2921150e-5;

struct Site {
  double latitude_deg = 0.0;
  double height_m = 0.0;
  std::optional<double> gravity_mps2;  // measured local g, when the lab has one
};

// WGS-84 normal gravity: Somigliana's closed formula on the ellipsoid with the second-order
// free-air correction for height.
double normal_gravity_mps2(double latitude_deg, double height_m);

// site.gravity_mps2 if given, else normal_gravity_mps2.
double site_gravity_mps2(const Site& site);

Eigen::Vector3d earth_rate_enu_radps(double latitude_deg);

// Mean rate over whole revolutions of a spin about spin_body_radps (the table rate in body
// axes, Earth rate excluded), given A (ENU → body) at the step's start.
Eigen::Vector3d rate_step_reference_body_radps(const Eigen::Matrix3d& A,
                                               const Eigen::Vector3d& spin_body_radps,
                                               double latitude_deg);

}  // namespace calstand::calibration
