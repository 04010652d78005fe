#pragma once
// A simulated static calibration session of an accelerometer triad, for the EKF tests and the
// convergence study: K attitudes (Fibonacci-sphere directions of gravity in body axes,
// in a seeded shuffled order), each a dwell of raw samples
//   y = P·U·f + B + b_rw(t) + white,   |f| = g,
// with P = I + S (S_jj = e_j, S_jk = p_jk/2) and U a small rotation (invisible to |·|), a
// random-walk bias b_rw of strength K (m/s³/√Hz) running over the whole session, and white
// noise of density N (m/s²/√Hz). Moves between dwells take move_s.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "calibration/triad_estimate.hpp"

namespace calstand::noise::sim {

struct Truth {
  calibration::Vector9d theta;  // bias | scale_error | nonorthogonality, kParameterNames order
  Eigen::Matrix3d P() const {
    Eigen::Matrix3d p = Eigen::Matrix3d::Identity();
    for (int j = 0; j < 3; ++j) p(j, j) += theta(3 + j);
    p(0, 1) = p(1, 0) = 0.5 * theta(6);
    p(0, 2) = p(2, 0) = 0.5 * theta(7);
    p(1, 2) = p(2, 1) = 0.5 * theta(8);
    return p;
  }
};

inline Truth default_truth() {
  Truth t;
  t.theta << 0.03, -0.02, 0.05, 1.5e-3, -1.0e-3, 2.0e-3, 1.0e-3, -2.0e-3, 0.5e-3;
  return t;
}

struct SessionSpec {
  int steps = 24;
  double dwell_s = 10.0;
  double move_s = 5.0;
  double rate_hz = 100.0;
  double g = 9.80665;
  double white = 1e-3;       // N, m/s²/√Hz
  double random_walk = 0.0;  // K, m/s³/√Hz
  unsigned seed = 1;
};

struct Step {
  Eigen::Vector3d f_body;  // reference specific force (|f| = g)
  double t_start_s = 0.0;
  std::vector<Eigen::Vector3d> samples;  // raw readings
};

inline std::vector<Step> simulate(const SessionSpec& s, const Truth& truth) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Eigen::Vector3d> dirs;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < s.steps; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / s.steps;
    const double r = std::sqrt(1.0 - z * z);
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  std::shuffle(dirs.begin(), dirs.end(), rng);
  const Eigen::Matrix3d U =
      Eigen::AngleAxisd(2e-3, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Matrix3d IM = truth.P() * U;
  const Eigen::Vector3d B = truth.theta.head<3>();
  const double dt = 1.0 / s.rate_hz;
  const auto n = static_cast<std::size_t>(std::llround(s.dwell_s * s.rate_hz));
  Eigen::Vector3d b_rw = Eigen::Vector3d::Zero();
  auto walk = [&](double seconds) {
    if (s.random_walk > 0.0)
      for (int j = 0; j < 3; ++j) b_rw(j) += s.random_walk * std::sqrt(seconds) * gauss(rng);
  };
  std::vector<Step> out;
  double t = 0.0;
  for (int i = 0; i < s.steps; ++i) {
    Step st;
    st.f_body = s.g * dirs[static_cast<std::size_t>(i)];
    st.t_start_s = t;
    const Eigen::Vector3d clean = IM * st.f_body + B;
    st.samples.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Vector3d y = clean + b_rw;
      for (int j = 0; j < 3; ++j) y(j) += s.white * std::sqrt(s.rate_hz) * gauss(rng);
      st.samples.push_back(y);
      walk(dt);
    }
    t += s.dwell_s;
    walk(s.move_s);
    t += s.move_s;
    out.push_back(std::move(st));
  }
  return out;
}

// Batch weighted nonlinear least squares on the same scalar equations the EKF uses, written
// independently (numeric Jacobian, Gauss–Newton, no prior): r_i(θ) = |P(θ)⁻¹(ȳ_i − B)| − g
// with weight 1/var_i, var_i = Σ_j w_ij² N²/T (w_i = P⁻¹u_i, u_i the unit residual vector).
struct BatchResult {
  calibration::Vector9d theta = calibration::Vector9d::Zero();
  calibration::Matrix9d covariance = calibration::Matrix9d::Zero();
  calibration::Vector9d sigma() const { return covariance.diagonal().cwiseSqrt(); }
};

inline BatchResult batch_ls(const std::vector<Step>& steps, std::size_t use, double white,
                            double rate_hz, double g) {
  const std::size_t m = std::min(use, steps.size());
  std::vector<Eigen::Vector3d> means(m);
  std::vector<double> T(m);
  for (std::size_t i = 0; i < m; ++i) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (const auto& y : steps[i].samples) s += y;
    means[i] = s / static_cast<double>(steps[i].samples.size());
    T[i] = static_cast<double>(steps[i].samples.size()) / rate_hz;
  }
  auto Pmat = [](const calibration::Vector9d& th) {
    Truth t;
    t.theta = th;
    return t.P();
  };
  auto residual = [&](const calibration::Vector9d& th, std::size_t i) {
    return (Pmat(th).inverse() * (means[i] - th.head<3>())).norm() - g;
  };
  BatchResult r;
  for (int it = 0; it < 30; ++it) {
    Eigen::MatrixXd J(static_cast<Eigen::Index>(m), 9);
    Eigen::VectorXd res(static_cast<Eigen::Index>(m)), wts(static_cast<Eigen::Index>(m));
    for (std::size_t i = 0; i < m; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      res(ii) = residual(r.theta, i);
      for (int j = 0; j < 9; ++j) {
        calibration::Vector9d a = r.theta, b = r.theta;
        const double h = 1e-7;
        a(j) += h;
        b(j) -= h;
        J(ii, j) = (residual(a, i) - residual(b, i)) / (2 * h);
      }
      const Eigen::Matrix3d Pinv = Pmat(r.theta).inverse();
      const Eigen::Vector3d u = (Pinv * (means[i] - r.theta.head<3>())).normalized();
      wts(ii) = 1.0 / ((Pinv * u).squaredNorm() * white * white / T[i]);
    }
    const Eigen::MatrixXd JtW = J.transpose() * wts.asDiagonal();
    const Eigen::MatrixXd N = JtW * J;
    const Eigen::VectorXd step = N.ldlt().solve(-JtW * res);
    r.theta += step;
    r.covariance = N.inverse();
    if (step.norm() < 1e-13) break;
  }
  return r;
}

}  // namespace calstand::noise::sim
