#pragma once
// One finished plan step as the calibration core sees it: a row of positions.csv (docs/formats.md).
// Everything is SI: m/s², rad/s. Attitudes are the paper's quaternion, ENU → body.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calibration/attitude.hpp"

namespace calstand::calibration {

enum class StepKind { static_step, rate_step };

struct Position {
  int index = 0;
  StepKind kind = StepKind::static_step;
  double t_start_s = 0.0, t_end_s = 0.0;
  int samples = 0;  // samples averaged into the means; 0 = unknown

  std::map<std::string, double> cmd_deg;  // commanded stand angle per axis name
  std::map<std::string, double> enc_deg;  // encoder stand angle per axis name

  Quaternion q_encoder;                   // attitude from the encoder angles (or the only one)
  std::optional<Quaternion> q_commanded;  // attitude from the commanded angles

  // Table angular rate in body axes at the step's start (rad/s, Earth rate excluded); zero on
  // static steps.
  Eigen::Vector3d rate_body_radps = Eigen::Vector3d::Zero();

  Eigen::Vector3d acc_mean_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_mean_radps = Eigen::Vector3d::Zero();
  // False when the row holds no mean of that triad (a single-triad positions.csv): the mean
  // above is then meaningless and the triad is not calibrated from this row.
  bool has_acc = true;
  bool has_gyro = true;
  std::optional<Eigen::Vector3d> acc_std_mps2;    // standard deviation of the samples
  std::optional<Eigen::Vector3d> gyro_std_radps;  // (not of the mean)
};

using Positions = std::vector<Position>;

}  // namespace calstand::calibration
