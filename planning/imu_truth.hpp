#pragma once
// A known IMU error model, y = (I + M)·x + B per triad (calibration/triad_model.hpp), and
// noise-free synthetic positions of a plan on a stand with given stand-angle errors. The truth side
// of the sensitivity study (planning/sensitivity_study.hpp) and of tests; pure, no I/O.

#include <Eigen/Core>
#include <vector>

#include "calibration/position.hpp"
#include "calibration/reference.hpp"
#include "calibration/stand_chain.hpp"
#include "calibration/triad_model.hpp"
#include "planning/nominal_steps.hpp"

namespace calstand::plans {

// M full (the scalar method sees its diagonal and pairs), B in m/s² or rad/s.
using TriadTruth = calibration::TriadModel;

struct ImuTruth {
  TriadTruth accelerometer;
  TriadTruth gyroscope;
};

// The paper's input values (Avrutov & Mazepa 2012, normalised): b_j = 2·10⁻⁴ (of the
// reference magnitude), e_x = 2·10⁻⁴, e_y = e_z = 4·10⁻⁴, δ_xz = 2·10⁻⁴, δ_yz = −2·10⁻⁴,
// δ_zy = −2·10⁻⁴. The seed text breaks off after δ_zy; the remaining δ_xy, δ_yx, δ_zx are
// taken as 2·10⁻⁴ here, so that every pair p = δ_jk + δ_kj is non-zero (a relative error of a
// zero parameter is undefined). Both triads get the same normalised values; the biases are
// scaled by g and by gyro_reference_radps.
ImuTruth paper_truth(double g_mps2, double gyro_reference_radps);

// One position per plan step as the daemon would record it with a perfect IMU of that truth:
// commanded angles = the plan's, encoder (true) angles = commanded + offsets_deg (per axis,
// outermost first), q_encoder from the true angles, q_commanded from the commanded ones,
// rate_body_radps the true table rate in body axes; means exact, no stated noise.
calibration::Positions synthetic_positions(const std::vector<NominalStep>& steps,
                                           const calibration::StandChain& chain,
                                           const std::vector<double>& offsets_deg,
                                           const ImuTruth& truth, const calibration::Site& site);

}  // namespace calstand::plans
