#pragma once
// Test-side bounds on the covariance of the 9 scalar parameters, written from docs/calibration.md
// and the forward model y_i = (I + M) x_i + B + n_i, n_i ~ N(0, C_i) alone (not from the library):
//
//   attitude_free_crb   the Cramér–Rao bound of the vector observations when the direction of
//                       each row's reference is unknown (2 nuisance angles a row, |x_i| known):
//                       what any estimator that does not use the attitude — the scalar
//                       method — can at best reach, at any signal-to-noise ratio;
//   known_attitude_crb  the Cramér–Rao bound of the same observations with the attitude known
//                       (12 unknowns M, B), carried to the 9 numbers by their Jacobian: what
//                       an attitude-based fit (the vector method) can at best reach;
//   norm_moment_bound   the covariance the unbiased squared-norm estimating equation attains
//                       (its Godambe information Σ h hᵀ/v, h = ∂E[q]/∂θ, v = Var q) for the
//                       rows flagged `squared`, and the plain norm residual's for the others.
// Derivatives by central differences of the forward model; the 9 numbers of a truth from
// Eigen's matrix square root (sim_truth.hpp).

#include <Eigen/Dense>
#include <vector>

#include "sim_truth.hpp"

namespace calstand::calibration::test {

// Cramér–Rao bound of the 9 parameters for what the scalar method sees: rows y_i = P·d_i + B
// + n_i with |d_i| = |x_i| known and the direction of d_i unknown (2 nuisance angles a row),
// n_i ~ N(0, Σ_i). Fisher information of (θ, angles) from the forward model's Jacobian at
// truth, the angles eliminated by inverting the whole matrix.
inline Matrix9d attitude_free_crb(const TriadTruth& truth, const std::vector<Eigen::Vector3d>& x,
                                  const std::vector<Eigen::Matrix3d>& cov) {
  const Vector9d th = truth.theta();
  Eigen::Matrix3d P;
  P << 1 + th(3), th(6) / 2, th(7) / 2, th(6) / 2, 1 + th(4), th(8) / 2, th(7) / 2, th(8) / 2,
      1 + th(5);
  const Eigen::Matrix3d U = P.inverse() * (Eigen::Matrix3d::Identity() + truth.M);  // the rotation
  const int n = static_cast<int>(x.size());
  const int dim = 9 + 2 * n;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(dim, dim);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = U * x[i];
    // Tangent directions at d.
    Eigen::Vector3d t1 = d.unitOrthogonal();
    Eigen::Vector3d t2 = d.normalized().cross(t1);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, dim);
    J.block<3, 3>(0, 0).setIdentity();
    const Eigen::Matrix3d E[6] = {(Eigen::Matrix3d() << 1, 0, 0, 0, 0, 0, 0, 0, 0).finished(),
                                  (Eigen::Matrix3d() << 0, 0, 0, 0, 1, 0, 0, 0, 0).finished(),
                                  (Eigen::Matrix3d() << 0, 0, 0, 0, 0, 0, 0, 0, 1).finished(),
                                  (Eigen::Matrix3d() << 0, .5, 0, .5, 0, 0, 0, 0, 0).finished(),
                                  (Eigen::Matrix3d() << 0, 0, .5, 0, 0, 0, .5, 0, 0).finished(),
                                  (Eigen::Matrix3d() << 0, 0, 0, 0, 0, .5, 0, .5, 0).finished()};
    for (int k = 0; k < 6; ++k) J.col(3 + k) = E[k] * d;
    J.col(9 + 2 * i) = P * t1 * d.norm();
    J.col(10 + 2 * i) = P * t2 * d.norm();
    F += J.transpose() * cov[i].inverse() * J;
  }
  return F.inverse().topLeftCorner<9, 9>();
}

namespace bounds_detail {

// P(θ) of docs/calibration.md: I + diag(e) + ½ [[0, p_xy, p_xz], [p_xy, 0, p_yz], [p_xz, p_yz, 0]].
inline Eigen::Matrix3d P_of(const Vector9d& t) {
  Eigen::Matrix3d P;
  P << 1 + t(3), t(6) / 2, t(7) / 2, t(6) / 2, 1 + t(4), t(8) / 2, t(7) / 2, t(8) / 2, 1 + t(5);
  return P;
}

inline double step_for(int k, double bias_scale) { return 1e-6 * (k < 3 ? bias_scale : 1.0); }

}  // namespace bounds_detail

// M row-major (9) and B (3) → the 9 numbers; ∂θ/∂(M, B) by central differences.
inline Matrix9d known_attitude_crb(const TriadTruth& truth, const std::vector<Eigen::Vector3d>& x,
                                   const std::vector<Eigen::Matrix3d>& cov) {
  // Dynamic sizes: fixed 12 × 12 products and inverses cost seconds of compile per unit.
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(12, 12);
  for (std::size_t i = 0; i < x.size(); ++i) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, 12);
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) J(j, 3 * j + k) = x[i](k);  // ∂y_j/∂M_jk
      J(j, 9 + j) = 1.0;                                      // ∂y_j/∂B_j
    }
    F += J.transpose() * cov[i].inverse() * J;
  }
  const double bscale = std::max(truth.B.norm(), 1e-12);
  Eigen::MatrixXd G(9, 12);
  for (int k = 0; k < 12; ++k) {
    const double h = k < 9 ? 1e-6 : 1e-6 * bscale;
    TriadTruth a = truth, b = truth;
    if (k < 9) {
      a.M(k / 3, k % 3) += h;
      b.M(k / 3, k % 3) -= h;
    } else {
      a.B(k - 9) += h;
      b.B(k - 9) -= h;
    }
    G.col(k) = (a.theta() - b.theta()) / (2 * h);
  }
  return G * F.inverse() * G.transpose();
}

// squared[i]: row i enters through q = |P⁻¹(y − B)|² − |x|² − tr(P⁻¹CP⁻ᵀ), else through
// r = |P⁻¹(y − B)| − |x|.
inline Matrix9d norm_moment_bound(const TriadTruth& truth, const std::vector<Eigen::Vector3d>& x,
                                  const std::vector<Eigen::Matrix3d>& cov,
                                  const std::vector<bool>& squared) {
  using bounds_detail::P_of;
  const Vector9d th = truth.theta();
  const double bscale = std::max(truth.B.norm(), 1e-12);
  Matrix9d info = Matrix9d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d ybar = truth.measure(x[i]);  // noise-free mean
    // E[q](θ) = |P⁻¹(ȳ − B)|² − |x|² (the trace term cancels the noise), E[r](θ) ≈ |P⁻¹(ȳ − B)| −
    // |x|.
    const auto mean_of = [&](const Vector9d& t) {
      const double zn = (P_of(t).inverse() * (ybar - t.head<3>())).norm();
      return squared[i] ? zn * zn : zn;
    };
    Vector9d h;
    for (int k = 0; k < 9; ++k) {
      Vector9d a = th, b = th;
      const double s = bounds_detail::step_for(k, bscale);
      a(k) += s, b(k) -= s;
      h(k) = (mean_of(a) - mean_of(b)) / (2 * s);
    }
    const Eigen::Matrix3d Pinv = P_of(th).inverse();
    const Eigen::Matrix3d Ct = Pinv * cov[i] * Pinv.transpose();
    const Eigen::Vector3d d = Pinv * (ybar - th.head<3>());
    // Variance of a Gaussian quadratic form |d + n|², n ~ N(0, Ct): 4 dᵀCt d + 2 tr(Ct²);
    // of the norm to first order: ûᵀ Ct û.
    const double v = squared[i] ? 4 * d.dot(Ct * d) + 2 * (Ct * Ct).trace()
                                : d.normalized().dot(Ct * d.normalized());
    info += h * h.transpose() / v;
  }
  return info.inverse();
}

}  // namespace calstand::calibration::test
