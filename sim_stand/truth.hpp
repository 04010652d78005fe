#pragma once
// The simulator's truth in result.json's keys (docs/formats.md), for `sim_stand --print-truth` and
// for tests that compare an estimate with it.
//
// Per triad:
//   "bias": B, "scale_error": e_j = M_jj, "nonorthogonality": p_jk = M_jk + M_kj
//       — the first-order quantities the linear method estimates;
//   "exact": {"scale_error": P_jj − 1, "nonorthogonality": 2 P_jk,
//             "compensation": {"matrix": P⁻¹, "bias": B}}
//       — what the nonlinear method estimates, P = ((I + M)(I + M)ᵀ)^½ the symmetric factor;
//   "misalignment": M — the full matrix the vector method estimates;
//   plus the noise terms of [sim.accelerometer] / [sim.gyroscope] under "noise".
// "site": {"latitude_deg", "gravity_mps2"}, "seed", and the table's per-axis angle errors.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "config/stand_config.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

// P = ((I + M)(I + M)ᵀ)^½.
Eigen::Matrix3d symmetric_factor(const Eigen::Matrix3d& misalignment);

nlohmann::json triad_truth_json(const TriadTruth& truth);
nlohmann::json truth_json(const config::StandConfig& stand, const SimConfig& sim);

}  // namespace calstand::sim
