#pragma once
// Test-side data generation for the calibration tests, written from docs/calibration.md alone (not
// from the library's internals): a known truth M, B per triad, attitudes, reference vectors and
// measured means y = (I + M)·x + B + noise. The 9-number truth is computed here from the
// polar decomposition of I + M (its SVD), independent of the library's eigen-decomposition of
// (I + M)(I + M)ᵀ in scale_model.cpp. (Eigen's general matrix square root, used before, agrees
// to 4e-15 on 1,000 random M of 5 %, but instantiating it took 55 s of compile per unit.)

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "calibration/attitude.hpp"
#include "calibration/position.hpp"
#include "calibration/reference.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration::test {

inline constexpr double kLat = 50.45;  // the site latitude of the simulated data, degrees

struct TriadTruth {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d B = Eigen::Vector3d::Zero();

  // [B, e_j = P_jj − 1, p_jk = 2 P_jk], P = ((I+M)(I+M)ᵀ)^½ (docs/calibration.md): the
  // symmetric factor of I + M = P·U, from I + M = W Σ Vᵀ as P = W Σ Wᵀ.
  Vector9d theta() const {
    const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + M;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU);
    const Eigen::Matrix3d P =
        svd.matrixU() * svd.singularValues().asDiagonal() * svd.matrixU().transpose();
    Vector9d t;
    t << B, P(0, 0) - 1, P(1, 1) - 1, P(2, 2) - 1, 2 * P(0, 1), 2 * P(0, 2), 2 * P(1, 2);
    return t;
  }
  // The paper's quantities [B, e_j = M_jj, p_jk = δ_jk + δ_kj]: equal to theta() to first
  // order, apart by O(|W|·|M|) with W the antisymmetric part of M.
  Vector9d theta_first_order() const {
    Vector9d t;
    t << B, M(0, 0), M(1, 1), M(2, 2), M(0, 1) + M(1, 0), M(0, 2) + M(2, 0), M(1, 2) + M(2, 1);
    return t;
  }
  Eigen::Vector3d measure(const Eigen::Vector3d& x) const {
    return (Eigen::Matrix3d::Identity() + M) * x + B;
  }
};

// A value of magnitude in [lo, hi] with a random sign.
inline double magnitude(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::bernoulli_distribution s(0.5);
  return (s(rng) ? 1.0 : -1.0) * u(rng);
}

inline TriadTruth random_truth(std::mt19937_64& rng, double bias_lo, double bias_hi,
                               double scale_lo, double scale_hi, double delta_lo, double delta_hi) {
  TriadTruth t;
  for (int j = 0; j < 3; ++j) {
    t.B(j) = magnitude(rng, bias_lo, bias_hi);
    for (int k = 0; k < 3; ++k)
      t.M(j, k) = j == k ? magnitude(rng, scale_lo, scale_hi) : magnitude(rng, delta_lo, delta_hi);
  }
  return t;
}

inline Quaternion random_attitude(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quaternion q = normalized({n(rng), n(rng), n(rng), n(rng)});
  if (q.a < 0) q = {-q.a, -q.b, -q.c, -q.d};
  return q;
}

inline Eigen::Vector3d gaussian3(std::mt19937_64& rng, const Eigen::Vector3d& sd) {
  std::normal_distribution<double> n(0.0, 1.0);
  return {sd.x() * n(rng), sd.y() * n(rng), sd.z() * n(rng)};
}

struct Grade {
  double acc_std_mps2 = 0.0;  // per-sample noise (0: noise-free, no std columns)
  double gyro_std_radps = 0.0;
  int samples = 1000;
};

// Earth rate in ENU at latitude φ, written out here from docs/calibration.md rather than taken from
// calibration/reference.hpp, so the truth does not share the code under test.
inline Eigen::Vector3d earth_rate_enu(double lat_deg) {
  const double phi = lat_deg * kDegToRad;
  return {0.0, kEarthRate_radps * std::cos(phi), kEarthRate_radps * std::sin(phi)};
}

// Static position: acc reads (I+M_a)·A·[0,0,g] + B_a, gyro (I+M_g)·A·Ω_enu + B_g.
inline Position static_position(std::mt19937_64& rng, int index, const Quaternion& q,
                                const TriadTruth& acc, const TriadTruth& gyro, double g,
                                double lat_deg, const Grade& grade) {
  Position p;
  p.index = index;
  p.q_encoder = q;
  p.q_commanded = q;
  p.samples = grade.samples;
  const Eigen::Matrix3d A = dcm_from_quaternion(q);
  const Eigen::Vector3d omega_enu = earth_rate_enu(lat_deg);
  p.acc_mean_mps2 = acc.measure(A * Eigen::Vector3d(0, 0, g));
  p.gyro_mean_radps = gyro.measure(A * omega_enu);
  if (grade.acc_std_mps2 > 0) {
    const Eigen::Vector3d sa = Eigen::Vector3d::Constant(grade.acc_std_mps2);
    const Eigen::Vector3d sg = Eigen::Vector3d::Constant(grade.gyro_std_radps);
    p.acc_mean_mps2 += gaussian3(rng, sa / std::sqrt(grade.samples));
    p.gyro_mean_radps += gaussian3(rng, sg / std::sqrt(grade.samples));
    p.acc_std_mps2 = sa;
    p.gyro_std_radps = sg;
  }
  return p;
}

// Rate step: whole revolutions at rate_radps about the table axis n_enu (unit, ENU); the
// mean body rate is the spin plus Earth rate's component along the spin axis.
inline Position rate_position(std::mt19937_64& rng, int index, const Quaternion& q,
                              const Eigen::Vector3d& n_enu, double rate_radps,
                              const TriadTruth& gyro, double lat_deg, const Grade& grade) {
  Position p;
  p.index = index;
  p.kind = StepKind::rate_step;
  p.q_encoder = q;
  p.q_commanded = q;
  p.samples = grade.samples;
  const Eigen::Matrix3d A = dcm_from_quaternion(q);
  const Eigen::Vector3d omega_enu = earth_rate_enu(lat_deg);
  const Eigen::Vector3d n_body = A * n_enu;
  p.rate_body_radps = rate_radps * n_body;
  const Eigen::Vector3d x = (rate_radps + omega_enu.dot(n_enu)) * n_body;
  p.gyro_mean_radps = gyro.measure(x);
  p.acc_mean_mps2 = Eigen::Vector3d(0.3, -0.2, 9.9);  // spinning: not used by the core
  if (grade.gyro_std_radps > 0) {
    const Eigen::Vector3d sg = Eigen::Vector3d::Constant(grade.gyro_std_radps);
    p.gyro_mean_radps += gaussian3(rng, sg / std::sqrt(grade.samples));
    p.gyro_std_radps = sg;
    p.acc_std_mps2 = Eigen::Vector3d::Constant(grade.acc_std_mps2);
  }
  return p;
}

}  // namespace calstand::calibration::test
