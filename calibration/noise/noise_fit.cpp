// Weighted NNLS fit of the IEEE 952 Allan-variance model; see noise_fit.hpp.
#include "calibration/noise/noise_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace calstand::noise {
namespace {

constexpr double kFlicker = 2.0 * std::numbers::ln2 / std::numbers::pi;  // σ² = kFlicker·B²

// Basis of σ²(τ) in c = (Q², N², B², K², R²).
std::array<double, 5> basis(double tau) {
  return {3.0 / (tau * tau), 1.0 / tau, kFlicker, tau / 3.0, tau * tau / 2.0};
}

NoiseType type_of_term(int j) {
  switch (j) {
    case 0:
      return NoiseType::white_pm;
    case 1:
      return NoiseType::white_fm;
    case 2:
      return NoiseType::flicker_fm;
    default:
      return NoiseType::random_walk_fm;
  }
}

}  // namespace

double model_avar(const NoiseTerms& t, double tau_s) {
  const auto f = basis(tau_s);
  return f[0] * t.quantization * t.quantization + f[1] * t.white * t.white +
         f[2] * t.bias_instability * t.bias_instability + f[3] * t.random_walk * t.random_walk +
         f[4] * t.ramp * t.ramp;
}

std::vector<double> nnls(const std::vector<std::vector<double>>& A_rows,
                         const std::vector<double>& b_in) {
  const auto m = static_cast<Eigen::Index>(A_rows.size());
  if (m == 0) return {};
  const auto n = static_cast<Eigen::Index>(A_rows[0].size());
  Eigen::MatrixXd A(m, n);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      A(i, j) = A_rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(b_in.data(), m);
  // Column scaling: the basis spans τ⁻² … τ² over many decades.
  Eigen::VectorXd scale(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double s = A.col(j).norm();
    scale(j) = s > 0.0 ? s : 1.0;
    A.col(j) /= scale(j);
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  const double tol = 1e-12 * std::max(1.0, b.norm());
  auto solve_passive = [&](Eigen::VectorXd& z) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    Eigen::MatrixXd Ap(m, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k)
      Ap.col(static_cast<Eigen::Index>(k)) = A.col(idx[k]);
    const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(b);
    z.setZero(n);
    for (std::size_t k = 0; k < idx.size(); ++k) z(idx[k]) = zp(static_cast<Eigen::Index>(k));
  };
  for (int outer = 0; outer < 3 * n + 10; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w(j) > best) {
        best = w(j);
        t = j;
      }
    if (t < 0) break;
    passive[static_cast<std::size_t>(t)] = true;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      Eigen::VectorXd z;
      solve_passive(z);
      bool all_positive = true;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0) all_positive = false;
      if (all_positive) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0)
          alpha = std::min(alpha, x(j) / (x(j) - z(j)));
      x += alpha * (z - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x(j) <= 1e-15) {
          passive[static_cast<std::size_t>(j)] = false;
          x(j) = 0.0;
        }
    }
  }
  std::vector<double> out(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j)
    out[static_cast<std::size_t>(j)] = std::max(0.0, x(j) / scale(j));
  return out;
}

namespace {

// Rows of the weighted least-squares problem: basis(τ_i)/sd_i · c ≈ avar_i/sd_i.
struct WeightedDesign {
  std::vector<std::vector<double>> A;
  std::vector<double> b;
};

WeightedDesign weighted_design(const AllanCurve& curve, const std::vector<double>& sd) {
  const std::size_t P = curve.points.size();
  WeightedDesign d{std::vector<std::vector<double>>(P, std::vector<double>(5)),
                   std::vector<double>(P)};
  for (std::size_t i = 0; i < P; ++i) {
    const double s = sd[i] > 0.0 ? sd[i] : 1.0;
    const auto f = basis(curve.points[i].tau_s);
    for (std::size_t j = 0; j < 5; ++j) d.A[i][j] = f[j] / s;
    d.b[i] = curve.points[i].avar / s;
  }
  return d;
}

// Dominant term per point, then edf and sd from the model (see the header).
void reweight(const AllanCurve& curve, const std::vector<double>& c, const NoiseFitOptions& options,
              NoiseFit& fit, std::vector<double>& sd) {
  const std::size_t P = curve.points.size();
  fit.dominant.assign(P, NoiseType::white_fm);
  for (std::size_t i = 0; i < P; ++i) {
    const auto f = basis(curve.points[i].tau_s);
    int best = 1;
    double best_v = -1.0;
    double total = 0.0;
    for (int j = 0; j < 5; ++j) {
      const double v = f[static_cast<std::size_t>(j)] * c[static_cast<std::size_t>(j)];
      total += v;
      if (v > best_v) {
        best_v = v;
        best = j;
      }
    }
    fit.dominant[i] = type_of_term(best);
    const double edf = options.refine_confidence
                           ? edf_overlapping(fit.dominant[i], curve.samples, curve.points[i].m)
                           : curve.points[i].edf;
    // A model value of 0 (all terms clamped) falls back to the measured variance.
    const double level = total > 0.0 ? total : curve.points[i].avar;
    sd[i] = level * std::sqrt(2.0 / edf);
  }
}

// Residual and covariance of the resolved coefficients with the final weights.
void set_sigma(NoiseFit& fit, const WeightedDesign& d, const std::vector<double>& c) {
  const std::size_t P = d.b.size();
  std::vector<int> act;
  for (int j = 0; j < 5; ++j)
    if (fit.resolved[static_cast<std::size_t>(j)]) act.push_back(j);
  double chi2 = 0.0;
  for (std::size_t i = 0; i < P; ++i) {
    double r = -d.b[i];
    for (std::size_t j = 0; j < 5; ++j) r += d.A[i][j] * c[j];
    chi2 += r * r;
  }
  const auto dof = static_cast<double>(P) - static_cast<double>(act.size());
  fit.chi2_per_dof = dof > 0.0 ? chi2 / dof : 0.0;
  if (act.empty()) return;
  const auto k = static_cast<Eigen::Index>(act.size());
  Eigen::MatrixXd J(static_cast<Eigen::Index>(P), k);
  for (std::size_t i = 0; i < P; ++i)
    for (Eigen::Index a = 0; a < k; ++a)
      J(static_cast<Eigen::Index>(i), a) =
          d.A[i][static_cast<std::size_t>(act[static_cast<std::size_t>(a)])];
  // Scale columns for a stable inverse of the normal matrix.
  Eigen::VectorXd s = J.colwise().norm().transpose();
  for (Eigen::Index a = 0; a < k; ++a) J.col(a) /= s(a);
  const Eigen::MatrixXd cov_scaled = (J.transpose() * J).inverse();
  for (Eigen::Index a = 0; a < k; ++a) {
    const auto j = static_cast<std::size_t>(act[static_cast<std::size_t>(a)]);
    const double var_c = cov_scaled(a, a) / (s(a) * s(a));
    // σ(√c) = σ(c) / (2√c), the delta method.
    fit.sigma[j] = std::sqrt(std::max(0.0, var_c)) / (2.0 * std::sqrt(c[j]));
  }
}

// τ of the minimum of the fitted σ(τ), on a fine log grid over the measured range.
double minimum_tau(const NoiseTerms& terms, double t0, double t1) {
  double best_tau = t0, best_v = model_avar(terms, t0);
  const int steps = 2000;
  for (int i = 1; i <= steps; ++i) {
    const double tau = t0 * std::pow(t1 / t0, static_cast<double>(i) / steps);
    const double v = model_avar(terms, tau);
    if (v < best_v) {
      best_v = v;
      best_tau = tau;
    }
  }
  return best_tau;
}

}  // namespace

NoiseFit fit_noise_model(AllanCurve& curve, const NoiseFitOptions& options) {
  NoiseFit fit;
  const std::size_t P = curve.points.size();
  if (P == 0) throw std::invalid_argument("noise fit: the Allan curve has no points");
  std::vector<double> sd(P);
  for (std::size_t i = 0; i < P; ++i)
    sd[i] = curve.points[i].avar * std::sqrt(2.0 / curve.points[i].edf);

  std::vector<double> c(5, 0.0);
  WeightedDesign design;
  const int passes = 1 + std::max(0, options.iterations);
  for (int pass = 0; pass < passes; ++pass) {
    design = weighted_design(curve, sd);
    c = nnls(design.A, design.b);
    reweight(curve, c, options, fit, sd);
  }
  if (options.refine_confidence) set_confidence(curve, fit.dominant, options.confidence);

  fit.terms.quantization = std::sqrt(c[0]);
  fit.terms.white = std::sqrt(c[1]);
  fit.terms.bias_instability = std::sqrt(c[2]);
  fit.terms.random_walk = std::sqrt(c[3]);
  fit.terms.ramp = std::sqrt(c[4]);
  for (std::size_t j = 0; j < 5; ++j) fit.resolved[j] = c[j] > 0.0;
  set_sigma(fit, design, c);
  fit.terms.bias_instability_tau_s =
      minimum_tau(fit.terms, curve.points.front().tau_s, curve.points.back().tau_s);
  return fit;
}

}  // namespace calstand::noise
