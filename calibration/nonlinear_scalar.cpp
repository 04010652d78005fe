#include "calibration/nonlinear_scalar.hpp"

#include <Eigen/LU>
#include <algorithm>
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

// Residuals and Jacobian at θ_s (scaled parameters), weighted. The Jacobian is projected by
// `keep` (I − N₀N₀ᵀ, N₀ the null space of the attitude-based design, see below).
ScalarFit evaluate(const std::vector<Observation>& rows, const Vector9d& theta_s, double r0, bool stated,
                   const Matrix9d* keep = nullptr) {
  const int n = static_cast<int>(rows.size());
  ScalarFit f;
  f.r0 = r0;
  f.stated = stated;
  f.J_w.resize(n, 9);
  f.r_w.resize(n);
  f.r_abs.resize(n);
  Vector9d theta = theta_s;
  theta.head<3>() *= r0;
  const Eigen::Matrix3d Pinv = symmetric_factor(theta).inverse();
  const Eigen::Vector3d B = theta.head<3>();
  for (int i = 0; i < n; ++i) {
    const Observation& o = rows[i];
    const Eigen::Vector3d z = Pinv * (o.y - B);
    const double zn = z.norm();
    const Eigen::Vector3d u = zn > 0 ? Eigen::Vector3d(z / zn) : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d v = Pinv.transpose() * u;  // ∂r/∂P_jk = −v_j z_k
    Eigen::Matrix<double, 1, 9> row;
    row.head<3>() = -v.transpose() * r0;  // ∂r/∂(B/r0)
    row(3) = -v(0) * z(0);
    row(4) = -v(1) * z(1);
    row(5) = -v(2) * z(2);
    row(6) = -0.5 * (v(0) * z(1) + v(1) * z(0));
    row(7) = -0.5 * (v(0) * z(2) + v(2) * z(0));
    row(8) = -0.5 * (v(1) * z(2) + v(2) * z(1));
    const double r = zn - o.x.norm();
    const double sigma = stated ? std::sqrt(u.dot(Pinv * *o.cov_y * Pinv.transpose() * u)) : 1.0;
    f.J_w.row(i) = row / sigma;
    f.r_w(i) = -r / sigma;  // measured − model, as in the linear fit: δ solves J δ ≈ r_w
    f.r_abs(i) = -r;
  }
  if (keep) f.J_w = f.J_w * *keep;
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
std::optional<Matrix9d> structural_projector(const std::vector<Observation>& rows, double r0, bool stated) {
  std::vector<Observation> ideal = rows;
  for (auto& o : ideal) o.y = o.x;
  const ObservabilityReport obs = analyse_observability(evaluate(ideal, Vector9d::Zero(), r0, stated).J_w);
  if (obs.rank == 9) return std::nullopt;
  return Matrix9d(Matrix9d::Identity() - obs.null_space * obs.null_space.transpose());
}

}  // namespace

TriadEstimate solve_nonlinear_from(const std::vector<Observation>& rows, const Vector9d& theta_start) {
  const double r0 = reference_magnitude(rows);
  const bool stated = noise_stated(rows);
  Vector9d theta_s = theta_start;
  theta_s.head<3>() /= r0;

  const std::optional<Matrix9d> projector = structural_projector(rows, r0, stated);
  const Matrix9d* keep = projector ? &*projector : nullptr;
  ScalarFit f = evaluate(rows, theta_s, r0, stated, keep);
  const int rank = analyse_observability(f.J_w).rank;
  const int n = static_cast<int>(rows.size());
  double cost = f.r_w.squaredNorm();
  for (int it = 0; it < kMaxIterations; ++it) {
    // Gauss–Newton: r + J δ → 0 with J = ∂r/∂θ gives δ = −J⁺ r = J⁺ r_w.
    const Vector9d step = truncated_solve(f.J_w, f.r_w, rank);
    // Converged when the step is below a thousandth of the parameters' sigma: ‖J_w δ‖² is
    // the step's length in sigma units squared (σ² estimated as cost/(n − rank), ≈ 1 when the
    // noise is stated). Noise-free data have cost → 0, so they iterate to the rounding floor.
    // Then take the step without a line search: the weights depend on θ, so near the optimum
    // the cost comparisons of a line search only compare rounding and reweighting noise.
    const double dof = std::max(1, n - rank);
    const double predicted = (f.J_w * step).squaredNorm();
    if (predicted <= 1e-6 * cost / dof || step.cwiseAbs().maxCoeff() < kStepTolerance) {
      theta_s += step;
      f = evaluate(rows, theta_s, r0, stated, keep);
      break;
    }
    double scale = 1.0;
    bool accepted = false;
    for (int h = 0; h < kMaxHalvings; ++h, scale *= 0.5) {
      const Vector9d trial = theta_s + scale * step;
      ScalarFit ft = evaluate(rows, trial, r0, stated, keep);
      const double c = ft.r_w.squaredNorm();
      if (c <= cost || !std::isfinite(cost)) {
        theta_s = trial;
        f = std::move(ft);
        cost = c;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }

  TriadEstimate t;
  t.theta = theta_s;
  t.theta.head<3>() *= r0;
  finish_scalar_estimate(t, f, rows);
  return t;
}

TriadEstimate solve_nonlinear(const std::vector<Observation>& rows) {
  const TriadEstimate start = solve_linear(rows);
  return solve_nonlinear_from(rows, start.theta);
}

}  // namespace calstand::calibration
