#include "calibration/nonlinear_scalar.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "calibration/least_squares.hpp"
#include "calibration/linear_scalar.hpp"
#include "calibration/observability.hpp"
#include "calibration/scalar_report.hpp"
#include "calibration/scale_model.hpp"

namespace calstand::calibration {

namespace {

constexpr int kMaxIterations = 50;
constexpr int kMaxHalvings = 30;
// On the scaled (dimensionless) parameters. Gauss–Newton converges quadratically here, so the
// step after one of 1e-12 is at rounding level: stopping there loses nothing measurable.
constexpr double kStepTolerance = 1e-12;
// The largest share the second-order terms may add to a variance of the estimate before the
// squared rows are left out (see the header; measured in docs/calibration.md).
constexpr double kSecondOrderLimit = 0.1;

using Row9 = Eigen::Matrix<double, 1, 9>;

// ∂|z|/∂θ_s at z with u = z/|z| (see the header); biases in units of r0.
Row9 norm_jacobian(const Eigen::Matrix3d& Pinv, const Eigen::Vector3d& z, const Eigen::Vector3d& u,
                   double r0) {
  const Eigen::Vector3d v = Pinv.transpose() * u;  // ∂r/∂P_jk = −v_j z_k
  Row9 row;
  row.head<3>() = -v.transpose() * r0;
  row(3) = -v(0) * z(0);
  row(4) = -v(1) * z(1);
  row(5) = -v(2) * z(2);
  row(6) = -0.5 * (v(0) * z(1) + v(1) * z(0));
  row(7) = -0.5 * (v(0) * z(2) + v(2) * z(0));
  row(8) = -0.5 * (v(1) * z(2) + v(2) * z(1));
  return row;
}

// Sankaran's normal approximation of a noncentral χ²(k, λ) variate X: a z-score for the
// squared rows' outlier test (their q is skewed at low signal-to-noise).
double sankaran_z(double X, double k, double lambda) {
  const double kl = k + lambda, k2l = k + 2.0 * lambda;
  const double h = 1.0 - (2.0 / 3.0) * kl * (k + 3.0 * lambda) / (k2l * k2l);
  const double p = k2l / (kl * kl);
  const double m = (h - 1.0) * (1.0 - 3.0 * h);
  const double mean = 1.0 + h * p * (h - 1.0 - 0.5 * (2.0 - h) * m * p);
  const double sd = h * std::sqrt(2.0 * p) * (1.0 + 0.5 * m * p);
  return (std::pow(std::max(X, 0.0) / kl, h) - mean) / sd;
}

struct RowTerms {
  Row9 J;          // weighted Jacobian row
  double r_w;      // weighted residual, measured − model
  double r_abs;    // residual in the triad's units
  double z_score;  // Gaussian-equivalent standardised residual (outlier test)
};

RowTerms norm_row(const Observation& o, const Eigen::Vector3d& y, const Eigen::Matrix3d& Pinv,
                  const Eigen::Vector3d& B, double r0, bool stated) {
  const Eigen::Vector3d z = Pinv * (y - B);
  const double zn = z.norm();
  const Eigen::Vector3d u = zn > 0 ? Eigen::Vector3d(z / zn) : Eigen::Vector3d::UnitX();
  const double r = zn - o.x.norm();
  const Eigen::Vector3d v = Pinv.transpose() * u;
  const double sigma = stated ? std::sqrt(v.dot(*o.cov_y * v)) : 1.0;
  // δ solves J δ ≈ r_w with r_w = measured − model, as in the linear fit.
  return {norm_jacobian(Pinv, z, u, r0) / sigma, -r / sigma, -r, -r / sigma};
}

// ∂z/∂θ_s (3 × 9) at z: −P⁻¹ [r0 I | diag(z) | the pairs' (e_j z_k + e_k z_j)/2].
Eigen::Matrix<double, 3, 9> z_jacobian(const Eigen::Matrix3d& Pinv, const Eigen::Vector3d& z,
                                       double r0) {
  Eigen::Matrix<double, 3, 9> D = Eigen::Matrix<double, 3, 9>::Zero();
  D.leftCols<3>().setIdentity();
  D.leftCols<3>() *= r0;
  for (int j = 0; j < 3; ++j) D(j, 3 + j) = z(j);
  D(0, 6) = 0.5 * z(1), D(1, 6) = 0.5 * z(0);
  D(0, 7) = 0.5 * z(2), D(2, 7) = 0.5 * z(0);
  D(1, 8) = 0.5 * z(2), D(2, 8) = 0.5 * z(1);
  return -Pinv * D;
}

// A squared row's residual q − b, b its second-order bias correction (0 before it is known).
RowTerms squared_row(const Observation& o, const Eigen::Vector3d& y, const Eigen::Matrix3d& Pinv,
                     const Eigen::Vector3d& B, double r0, double b) {
  const Eigen::Vector3d z = Pinv * (y - B);
  const Eigen::Matrix3d C = Pinv * *o.cov_y * Pinv.transpose();
  const double xn = o.x.norm();
  const double trace = C.trace();
  const double sigma = std::sqrt(4.0 * o.x.dot(C * o.x) + 2.0 * C.squaredNorm());
  const Row9 J = 2.0 * xn * norm_jacobian(Pinv, o.x, o.x / xn, r0) / sigma;
  const double zz = z.squaredNorm() - b;
  const double q = zz - xn * xn - trace;
  const double s2 = trace / 3.0;  // |z|²/s2 ≈ noncentral χ²(3, |x|²/s2)
  return {J, -q / sigma, -q / (2.0 * xn), -sankaran_z(zz / s2, 3.0, xn * xn / s2)};
}

// Residuals and Jacobian at θ_s (scaled parameters), weighted. The Jacobian is projected by
// `keep` (I − N₀N₀ᵀ, N₀ the null space of the attitude-based design, see below). With
// `ideal` every y is taken as its x (the noise-free design at P = I, B = 0).
ScalarFit evaluate(const std::vector<Observation>& rows, const Vector9d& theta_s, double r0,
                   bool stated, const Matrix9d* keep = nullptr, bool ideal = false,
                   const std::vector<double>* corrections = nullptr) {
  const int n = static_cast<int>(rows.size());
  ScalarFit f;
  f.r0 = r0;
  f.stated = stated;
  f.J_w.resize(n, 9);
  f.r_w.resize(n);
  f.r_abs.resize(n);
  f.z_score.resize(n);
  Vector9d theta = theta_s;
  theta.head<3>() *= r0;
  const Eigen::Matrix3d Pinv = symmetric_factor(theta).inverse();
  const Eigen::Vector3d B = theta.head<3>();
  for (int i = 0; i < n; ++i) {
    const Observation& o = rows[i];
    const Eigen::Vector3d& y = ideal ? o.x : o.y;
    const double b = corrections ? (*corrections)[static_cast<std::size_t>(i)] : 0.0;
    RowTerms t = o.residual == NormResidual::squared ? squared_row(o, y, Pinv, B, r0, b)
                                                     : norm_row(o, y, Pinv, B, r0, stated);
    if (keep) t.J = t.J * *keep;
    f.J_w.row(i) = t.J;
    f.r_w(i) = t.r_w;
    f.r_abs(i) = t.r_abs;
    f.z_score(i) = t.z_score;
  }
  return f;
}

// What the positions cannot resolve is decided by the attitude (the references' directions),
// not by the estimate: the Jacobian at P = I, B = 0 with z = x (the linear fit's design up to
// row scaling). At the estimate the compensated z_i carry the pairs' own tilt (~|p|), which
// would mix the pair directions of a 6-position set into the scale errors and turn a clean
// null space into a blurred one. Its null space N₀ is held fixed: the Jacobian is projected
// onto N₀'s complement, so Gauss–Newton never moves along N₀ and the report names the same
// unobservable parameters as the linear fit. With rank 9 (every complete plan) keep = I.
// Empty when the design has full rank (then nothing is projected).
std::optional<Matrix9d> structural_projector(const std::vector<Observation>& rows, double r0,
                                             bool stated) {
  const ScalarFit ideal = evaluate(rows, Vector9d::Zero(), r0, stated, nullptr, true);
  const ObservabilityReport obs = analyse_observability(ideal.J_w);
  if (obs.rank == 9) return std::nullopt;
  return Matrix9d(Matrix9d::Identity() - obs.null_space * obs.null_space.transpose());
}

// The fit at one θ_s with its Gauss–Newton correction: r + J δ → 0 with J = ∂r/∂θ gives
// δ = −J⁺ r = J⁺ r_w; merit = ‖J_w δ‖² (see the header).
struct Linearisation {
  ScalarFit fit;
  Vector9d step;
  double merit = 0.0;
  double cost = 0.0;
  int rank = 0;
};

struct Problem {
  const std::vector<Observation>& rows;
  double r0;
  bool stated;
  const Matrix9d* keep;                    // structural projector, or none
  const std::vector<double>* corrections;  // squared rows' bias correction b_i, or none
};

Linearisation linearise(const Problem& pb, const Vector9d& theta_s, int rank) {
  Linearisation l;
  l.fit = evaluate(pb.rows, theta_s, pb.r0, pb.stated, pb.keep, false, pb.corrections);
  const DesignSvd svd(l.fit.J_w);
  l.rank = rank >= 0 ? rank : numerical_rank(svd.singular_values());
  l.step = svd.solve(l.fit.J_w, l.fit.r_w, l.rank);
  l.merit = (l.fit.J_w * l.step).squaredNorm();
  l.cost = l.fit.r_w.squaredNorm();
  return l;
}

// Gauss–Newton from θ_s (updated in place) to the fixed point; returns the fit there.
Linearisation gauss_newton(const Problem& pb, Vector9d& theta_s, Linearisation cur) {
  const int n = static_cast<int>(pb.rows.size());
  for (int it = 0; it < kMaxIterations; ++it) {
    // Converged when the correction is below a thousandth of the parameters' sigma: ‖J_w δ‖²
    // is its length in sigma units squared (σ² estimated as cost/(n − rank), ≈ 1 when the
    // noise is stated). Noise-free data have cost → 0, so they iterate to the rounding floor.
    const double dof = std::max(1, n - cur.rank);
    if (cur.merit <= 1e-6 * cur.cost / dof || cur.step.cwiseAbs().maxCoeff() < kStepTolerance) {
      theta_s += cur.step;
      cur.fit = evaluate(pb.rows, theta_s, pb.r0, pb.stated, pb.keep, false, pb.corrections);
      return cur;
    }
    double scale = 1.0;
    bool accepted = false;
    for (int h = 0; h < kMaxHalvings && !accepted; ++h, scale *= 0.5) {
      const Vector9d trial = theta_s + scale * cur.step;
      Linearisation next = linearise(pb, trial, cur.rank);
      if (next.merit < cur.merit || !std::isfinite(cur.merit)) {
        theta_s = trial;
        cur = std::move(next);
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  return cur;
}

// (J_wᵀ J_w)⁺ over the leading `rank` directions: the covariance of θ̂_s for stated noise.
Matrix9d unit_covariance(const Eigen::MatrixXd& J_w, int rank) {
  const DesignSvd svd(J_w);
  const Eigen::VectorXd& s = svd.singular_values();
  Matrix9d cov = Matrix9d::Zero();
  for (int i = 0; i < rank; ++i) cov += svd.V().col(i) * svd.V().col(i).transpose() / (s(i) * s(i));
  return cov;
}

// Per row the squared rows' second-order bias correction at θ_s for the covariance cov_s of
// the estimate (scaled, unit noise), see the header; 0 for norm rows. Held fixed over the
// corrected Gauss–Newton pass: it changes with θ only at third order.
std::vector<double> bias_corrections(const Problem& pb, const Vector9d& theta_s,
                                     const Matrix9d& cov_s) {
  Vector9d theta = theta_s;
  theta.head<3>() *= pb.r0;
  const Eigen::Matrix3d Pinv = symmetric_factor(theta).inverse();
  std::vector<double> b(pb.rows.size(), 0.0);
  for (std::size_t i = 0; i < pb.rows.size(); ++i) {
    const Observation& o = pb.rows[i];
    if (o.residual != NormResidual::squared) continue;
    const Eigen::Matrix3d C = Pinv * *o.cov_y * Pinv.transpose();
    const double xn = o.x.norm();
    const double sigma = std::sqrt(4.0 * o.x.dot(C * o.x) + 2.0 * C.squaredNorm());
    Row9 J = 2.0 * xn * norm_jacobian(Pinv, o.x, o.x / xn, pb.r0) / sigma;
    if (pb.keep) J = J * *pb.keep;
    const Eigen::Matrix<double, 3, 9> G = z_jacobian(Pinv, o.x, pb.r0);
    // Fixed-size products through lazyProduct: Eigen sends a 3×9·9×9 product to its GEMM
    // kernel otherwise, a dispatch that costs more than the arithmetic here.
    const Eigen::Matrix<double, 3, 9> GS = G.lazyProduct(cov_s);
    const Eigen::Vector3d lever = GS.lazyProduct(J.transpose());
    b[i] = GS.cwiseProduct(G).sum() - 4.0 / sigma * o.x.dot(C * lever);
  }
  return b;
}

// A symmetric 9 × 9 matrix as its upper triangle, column by column: the per-row
// accumulations of second_order_covariance are symmetric, and packed they are one contiguous
// run of 45 for the vector unit instead of 81 entries (callgrind: ~1 M instructions of a
// 1,000-position solve went to the full 9 × 9 updates).
constexpr int kPacked9 = 45;
using Packed9 = Eigen::Matrix<double, kPacked9, 1>;

Matrix9d unpacked(const Packed9& p) {
  Matrix9d m;
  for (int j = 0, at = 0; j < 9; ++j)
    for (int i = 0; i <= j; ++i, ++at) m(i, j) = m(j, i) = p(at);
  return m;
}

// The covariance the squared rows add at second order (see the header): with Δ = θ̂ − θ,
// q_i(θ̂) carries 2 ñ_iᵀ G_i Δ + Δᵀ G_iᵀ G_i Δ beyond its first-order term (G_i = ∂z_i/∂θ_s),
// which cannot be neglected once the other rows leave B uncertain by a sizeable fraction of
// |x| (Earth rate). Both enter the estimating equation Σ J_iᵀ r_i = 0 and add
//   Σ [2 tr(K_k Σ K_l Σ) + Σ_i J_ik J_il 4 tr(G_i Σ G_iᵀ C̃_i)/σ_i²]_kl Σ,
// K_k = Σ_i J_ik G_iᵀ G_i / σ_i, Σ = cov_s the first-order covariance (scaled, unit noise).
Matrix9d second_order_covariance(const Problem& pb, const Vector9d& theta_s,
                                 const Matrix9d& cov_s) {
  Vector9d theta = theta_s;
  theta.head<3>() *= pb.r0;
  const Eigen::Matrix3d Pinv = symmetric_factor(theta).inverse();
  std::array<Packed9, 9> K;
  for (auto& k : K) k.setZero();
  Packed9 cross = Packed9::Zero();
  for (const Observation& o : pb.rows) {
    if (o.residual != NormResidual::squared) continue;
    const Eigen::Matrix3d C = Pinv * *o.cov_y * Pinv.transpose();
    const double xn = o.x.norm();
    const double sigma = std::sqrt(4.0 * o.x.dot(C * o.x) + 2.0 * C.squaredNorm());
    Row9 J = 2.0 * xn * norm_jacobian(Pinv, o.x, o.x / xn, pb.r0) / sigma;
    Eigen::Matrix<double, 3, 9> G = z_jacobian(Pinv, o.x, pb.r0);
    if (pb.keep) J = J * *pb.keep, G = G * *pb.keep;
    Packed9 H, JJ;  // GᵀG/σ and JᵀJ
    for (int j = 0, at = 0; j < 9; ++j)
      for (int i = 0; i <= j; ++i, ++at) {
        H(at) = G.col(i).dot(G.col(j)) / sigma;
        JJ(at) = J(i) * J(j);
      }
    for (int k = 0; k < 9; ++k) K[k] += J(k) * H;
    const Eigen::Matrix3d GSG = G.lazyProduct(cov_s).lazyProduct(G.transpose());
    cross += JJ * (4.0 * GSG.cwiseProduct(C).sum() / (sigma * sigma));
  }
  Matrix9d extra = unpacked(cross);
  Matrix9d KS[9];
  for (int k = 0; k < 9; ++k) KS[k] = unpacked(K[k]).lazyProduct(cov_s);
  for (int k = 0; k < 9; ++k)
    for (int l = 0; l < 9; ++l) extra(k, l) += 2.0 * KS[k].cwiseProduct(KS[l].transpose()).sum();
  return cov_s * extra * cov_s;
}

// One fit of the rows from θ (physical, updated in place): Gauss–Newton, and for squared rows
// the second pass with their bias correction and the second-order covariance. `second_order`
// gets the largest ratio of that covariance's diagonal to the first-order one (0 without
// squared rows).
Linearisation fit_rows(const std::vector<Observation>& rows, Vector9d& theta, double& second_order,
                       bool full_rank) {
  const double r0 = reference_magnitude(rows);
  const bool stated = noise_stated(rows);
  Vector9d theta_s = theta;
  theta_s.head<3>() /= r0;
  const std::optional<Matrix9d> projector =
      full_rank ? std::nullopt : structural_projector(rows, r0, stated);
  Problem pb{rows, r0, stated, projector ? &*projector : nullptr, nullptr};
  Linearisation start = linearise(pb, theta_s, -1);
  second_order = 0.0;
  if (!std::any_of(rows.begin(), rows.end(),
                   [](const Observation& o) { return o.residual == NormResidual::squared; })) {
    Linearisation fit = gauss_newton(pb, theta_s, std::move(start));
    theta = theta_s;
    theta.head<3>() *= r0;
    return fit;
  }
  // The squared rows' bias correction needs the estimate's covariance; the one at the start
  // serves: a start within a few sigma changes J, and so the covariance, at first order in
  // the step — a relative change of the correction far below its own size.
  const Matrix9d cov_s = unit_covariance(start.fit.J_w, start.rank);
  const std::vector<double> corrections = bias_corrections(pb, theta_s, cov_s);
  pb.corrections = &corrections;
  Linearisation fit = gauss_newton(pb, theta_s, linearise(pb, theta_s, start.rank));
  {
    fit.fit.extra_covariance = second_order_covariance(pb, theta_s, cov_s);
    for (int i = 0; i < 9; ++i)
      if (cov_s(i, i) > 0.0)
        second_order = std::max(second_order, fit.fit.extra_covariance(i, i) / cov_s(i, i));
  }
  theta = theta_s;
  theta.head<3>() *= r0;
  return fit;
}

// The linear start fits the norm rows only (linear_scalar.hpp); where squared rows carry
// much of what is known about B, that start can be off by a sizeable fraction of their |x|,
// and the squared rows' estimating equation — a sphere fit — has more than one root there.
// So B is refined first by the algebraic sphere fit of the squared rows with P held at the
// start: with w = P⁻¹y, β = P⁻¹B and c = |β|² taken as a fourth unknown,
//   2 wᵀβ − c = |w|² − |x|² − tr C̃        (each row weighted by its σ_q)
// is linear, and the start's own β with its covariance enters as a prior. Only the start
// changes: the fit that follows is the same from any start in its basin.
Vector9d refined_start(const std::vector<Observation>& rows, const TriadEstimate& start) {
  int squared = 0;
  for (const auto& o : rows) squared += o.residual == NormResidual::squared;
  const Eigen::Matrix3d cov_B = start.covariance.topLeftCorner<3, 3>();
  if (squared < 4 || !start.identifiable || cov_B.determinant() <= 0.0) return start.theta;
  const Eigen::Matrix3d P = symmetric_factor(start.theta);
  const Eigen::Matrix3d Pinv = P.inverse();
  const Eigen::Vector3d beta0 = Pinv * start.theta.head<3>();
  // Prior rows L⁻¹ (β − β0) with L Lᵀ the covariance of β0.
  const Eigen::Matrix3d L = (Pinv * cov_B * Pinv.transpose()).llt().matrixL();
  const Eigen::Matrix3d Linv = L.inverse();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(squared + 3, 4);
  Eigen::VectorXd b(squared + 3);
  A.topLeftCorner<3, 3>() = Linv;
  b.head<3>() = Linv * beta0;
  int k = 3;
  for (const auto& o : rows) {
    if (o.residual != NormResidual::squared) continue;
    const Eigen::Vector3d w = Pinv * o.y;
    const Eigen::Matrix3d C = Pinv * *o.cov_y * Pinv.transpose();
    const double sigma = std::sqrt(4.0 * o.x.dot(C * o.x) + 2.0 * C.squaredNorm());
    A.row(k) << 2.0 * w.transpose() / sigma, -1.0 / sigma;
    b(k) = (w.squaredNorm() - o.x.squaredNorm() - C.trace()) / sigma;
    ++k;
  }
  const Eigen::Vector4d sol = A.colPivHouseholderQr().solve(b);
  if (!sol.allFinite()) return start.theta;
  Vector9d theta = start.theta;
  theta.head<3>() = P * sol.head<3>();
  return theta;
}

// The fit from θ; with full_rank known (the attitude-based design resolves all nine) the
// structural projector is not needed.
TriadEstimate solve_from(const std::vector<Observation>& rows, const Vector9d& theta_start,
                         bool full_rank) {
  Vector9d theta = theta_start;
  double second_order = 0.0;
  Linearisation fit = fit_rows(rows, theta, second_order, full_rank);
  const std::vector<Observation>* used = &rows;
  std::vector<Observation> norm_rows;
  if (second_order > kSecondOrderLimit) {
    // Beyond the expansion that makes the squared rows unbiased and their sigma honest: fit
    // without them, unless the other rows resolve less.
    for (const auto& o : rows)
      if (o.residual == NormResidual::norm) norm_rows.push_back(o);
    Vector9d theta_norm = theta;
    double unused = 0.0;
    if (!norm_rows.empty()) {
      Linearisation fit_norm = fit_rows(norm_rows, theta_norm, unused, false);
      if (fit_norm.rank >= fit.rank) {
        fit = std::move(fit_norm);
        theta = theta_norm;
        used = &norm_rows;
      }
    }
  }
  TriadEstimate t;
  t.theta = theta;
  finish_scalar_estimate(t, fit.fit, *used);
  return t;
}

// The fit's first-order design at the truth and its squared rows' second-order covariance;
// `share` as in fit_rows.
struct DesignAtTruth {
  ScalarFit fit;
  int rank = 0;
  double share = 0.0;
};

DesignAtTruth design_at_truth(const std::vector<Observation>& rows) {
  DesignAtTruth d;
  const double r0 = reference_magnitude(rows);
  const std::optional<Matrix9d> projector = structural_projector(rows, r0, true);
  const Problem pb{rows, r0, true, projector ? &*projector : nullptr, nullptr};
  d.fit = evaluate(rows, Vector9d::Zero(), r0, true, pb.keep, true);
  d.rank = numerical_rank(DesignSvd(d.fit.J_w).singular_values());
  if (std::none_of(rows.begin(), rows.end(),
                   [](const Observation& o) { return o.residual == NormResidual::squared; }))
    return d;
  const Matrix9d cov_s = unit_covariance(d.fit.J_w, d.rank);
  d.fit.extra_covariance = second_order_covariance(pb, Vector9d::Zero(), cov_s);
  for (int i = 0; i < 9; ++i)
    if (cov_s(i, i) > 0.0) d.share = std::max(d.share, d.fit.extra_covariance(i, i) / cov_s(i, i));
  return d;
}

}  // namespace

NonlinearPrediction predict_nonlinear(const std::vector<Observation>& rows) {
  NonlinearPrediction p;
  if (rows.empty()) return p;
  DesignAtTruth d = design_at_truth(rows);
  p.rows = rows;
  p.second_order_share = d.share;
  if (d.share > kSecondOrderLimit) {
    // As solve_from: without the squared rows, unless the other rows resolve less.
    std::vector<Observation> norm_rows;
    for (const auto& o : rows)
      if (o.residual == NormResidual::norm) norm_rows.push_back(o);
    if (!norm_rows.empty()) {
      DesignAtTruth n = design_at_truth(norm_rows);
      if (n.rank >= d.rank) {
        p.squared_rows_left_out = static_cast<int>(rows.size() - norm_rows.size());
        p.rows = std::move(norm_rows);
        d = std::move(n);
      }
    }
  }
  p.r0 = d.fit.r0;
  p.J_w = std::move(d.fit.J_w);
  p.extra_covariance = d.fit.extra_covariance;
  return p;
}

TriadEstimate solve_nonlinear_from(const std::vector<Observation>& rows,
                                   const Vector9d& theta_start) {
  return solve_from(rows, theta_start, false);
}

TriadEstimate solve_nonlinear(const std::vector<Observation>& rows) {
  const TriadEstimate start = solve_linear(rows);
  // The linear fit's design is the attitude-based one the projector is built from (up to row
  // scaling), on the same rows or a subset: rank 9 there is rank 9 here.
  return solve_from(rows, refined_start(rows, start), start.rank == 9);
}

}  // namespace calstand::calibration
