#pragma once
// A plan laid out on a stand: for every step the stand angles, the nominal body attitude
// (ENU → body, from the commanded angles and the nominal mount) and, on rate steps, the
// table rate in body axes. What plan-check, the sensitivity study and the daemon's
// "commanded" attitudes are computed from. Pure: no I/O.
//
// Conventions: angles in degrees, outermost axis first (StandChain order); rates in rad/s.
// An axis a step leaves out keeps the angle of the previous step (0 before the first): the
// spinning axis of a rate step, and every axis of a prompt step without angles_deg.
// A prompt step with `mount` replaces the chain's mount from that step on.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "calibration/stand_chain.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

struct NominalStep {
  int step_index = 0;  // into plan.steps
  StepKind kind = StepKind::static_step;
  std::vector<double> angles_deg;  // outermost first, at the step's start
  int rate_axis = -1;              // chain index of the spinning axis, rate steps
  double rate_dps = 0.0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();            // ENU → body at the start
  Eigen::Vector3d spin_body_radps = Eigen::Vector3d::Zero();  // table rate, body axes
  std::optional<Eigen::Vector3d> remount_ek_deg;  // set once a prompt step has remounted
  double dwell_s = 0.0;  // time the means average over (rate: the revolutions)
};

// Throws calstand::LocatedError (at the step's line) for an axis name the chain lacks.
std::vector<NominalStep> nominal_steps(const Plan& plan, const calibration::StandChain& chain);

}  // namespace calstand::plans
