#pragma once
// The result of calibrating one triad (docs/calibration.md, docs/formats.md).
//
// Parameter vector θ (9), in this order everywhere (covariance, names, sigma):
//   bias x, y, z | scale_error x, y, z | nonorthogonality xy, xz, yz
// with p_jk = δ_jk + δ_kj, the symmetric ("coupled") pairs of M in y = (I + M)x + B.
// Names as in result.json: "bias.x", "scale_error.y", "nonorthogonality.xz", …

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace calstand::calibration {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

enum class Triad { accelerometer, gyroscope };
enum class Method { linear, nonlinear, vector };
enum class AttitudeSource { encoder, commanded };

inline constexpr std::array<const char*, 9> kParameterNames = {"bias.x",
                                                               "bias.y",
                                                               "bias.z",
                                                               "scale_error.x",
                                                               "scale_error.y",
                                                               "scale_error.z",
                                                               "nonorthogonality.xy",
                                                               "nonorthogonality.xz",
                                                               "nonorthogonality.yz"};

struct TriadEstimate {
  bool identifiable = true;  // false: no usable rows at all (reason says why)
  std::string reason;

  Vector9d theta = Vector9d::Zero();  // estimate; entries not estimated are 0
  std::array<bool, 9> estimated{};    // false → unobservable, reported as null
  Vector9d sigma = Vector9d::Zero();  // 1σ of each estimated entry
  Matrix9d covariance = Matrix9d::Zero();

  // Compensation x̂ = matrix · (y − bias): P⁻¹ and B for linear/nonlinear, (I+M)⁻¹ for vector.
  Eigen::Matrix3d compensation_matrix = Eigen::Matrix3d::Identity();
  Eigen::Vector3d compensation_bias = Eigen::Vector3d::Zero();

  std::optional<Eigen::Matrix3d> misalignment;  // full M (vector method only)

  int rows = 0;
  int rank = 0;
  double condition_number = 0.0;
  double residual_rms = 0.0;                  // in the units of the triad's measurement
  std::vector<double> residuals;              // one per row used, same units
  std::vector<int> outlier_rows;              // position indices whose residual does not fit
  std::vector<int> row_positions;             // position index of each row used (as residuals)
  std::vector<double> studentized_residuals;  // per row used: r/(σ·√(1−h)), σ stated or 1
  std::vector<std::string>
      unobservable;  // names or combinations, e.g. "scale_error.x - nonorthogonality.xy"
  bool sigma_from_residuals = false;  // true when no per-step noise was given
};

struct CalibrationResult {
  Method method = Method::nonlinear;
  AttitudeSource angles = AttitudeSource::encoder;
  double latitude_deg = 0.0;
  double gravity_mps2 = 0.0;
  TriadEstimate accelerometer;
  TriadEstimate gyroscope;
  bool latitude_known = true;  // false: latitude_deg is a placeholder, "latitude_deg": null
};

}  // namespace calstand::calibration
