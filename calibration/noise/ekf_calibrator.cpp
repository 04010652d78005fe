// Iterated EKF for the accelerometer triad; see ekf_calibrator.hpp for the model.
#include "calibration/noise/ekf_calibrator.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace calstand::noise {
namespace {

std::array<ChannelShapingFilter, 3> make_filters(const EkfOptions& o) {
  return {ChannelShapingFilter(o.acc_noise[0]), ChannelShapingFilter(o.acc_noise[1]),
          ChannelShapingFilter(o.acc_noise[2])};
}

}  // namespace

AccelerometerEkf::AccelerometerEkf(const EkfOptions& options)
    : options_(options), filters_(make_filters(options)) {
  if (!(options.sample_rate_hz > 0.0))
    throw std::invalid_argument("AccelerometerEkf: sample_rate_hz must be positive");
  if (options.gravity_mps2 < 0.0)
    throw std::invalid_argument("AccelerometerEkf: gravity_mps2 must be ≥ 0");
  if (options.shaping_states)
    for (const auto& f : filters_) {
      rw_ = rw_ || f.has_random_walk();
      gm_ = gm_ || f.has_gauss_markov();
    }
  int n = 9;
  if (rw_) {
    rw0_ = n;
    n += 3;
  }
  if (gm_) {
    gm0_ = n;
    n += 3;
  }
  x_ = Eigen::VectorXd::Zero(n);
  P_ = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < 3; ++j) {
    P_(j, j) = options.prior_sigma_bias_mps2 * options.prior_sigma_bias_mps2;
    P_(3 + j, 3 + j) = options.prior_sigma_scale * options.prior_sigma_scale;
    P_(6 + j, 6 + j) = options.prior_sigma_pair * options.prior_sigma_pair;
  }
  // b_rw starts at exactly 0 (B is the bias at the start); b_gm at its stationary spread.
  if (gm_)
    for (int j = 0; j < 3; ++j)
      P_(gm0_ + j, gm0_ + j) = filters_[static_cast<std::size_t>(j)].gm_variance();
  P0_inv9_ = P_.topLeftCorner(9, 9).inverse();
  x0_ = x_;
  P0_ = P_;
}

Eigen::Matrix3d AccelerometerEkf::P_matrix(const Eigen::VectorXd& x) const {
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  P(0, 0) += x(3);
  P(1, 1) += x(4);
  P(2, 2) += x(5);
  P(0, 1) = P(1, 0) = 0.5 * x(6);
  P(0, 2) = P(2, 0) = 0.5 * x(7);
  P(1, 2) = P(2, 1) = 0.5 * x(8);
  return P;
}

void AccelerometerEkf::propagate_interval(double t_mid_s) {
  const double dt = std::max(0.0, t_mid_s - t_last_mid_s_);
  t_last_mid_s_ = std::max(t_last_mid_s_, t_mid_s);
  if (dt == 0.0 || (!rw_ && !gm_)) return;
  const Eigen::Index n = x_.size();
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 3; ++j) {
    const auto& f = filters_[static_cast<std::size_t>(j)];
    if (rw_) q(rw0_ + j) = f.random_walk(dt).qd;
    if (gm_) {
      const ScalarStateModel m = f.gauss_markov(dt);
      F(gm0_ + j, gm0_ + j) = f.has_gauss_markov() ? m.phi : 0.0;
      q(gm0_ + j) = m.qd;
    }
  }
  x_ = F * x_;
  P_ = F * P_ * F.transpose();
  P_.diagonal() += q;
}

void AccelerometerEkf::add_step(const std::vector<Eigen::Vector3d>& acc_samples,
                                const Eigen::Vector3d& ref_body, double t_start_s) {
  const std::size_t n = acc_samples.size();
  if (n == 0) throw std::invalid_argument("AccelerometerEkf::add_step: no samples");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& s : acc_samples) {
    if (!s.allFinite())
      throw std::invalid_argument("AccelerometerEkf::add_step: non-finite sample");
    mean += s;
  }
  mean /= static_cast<double>(n);
  const double dt = 1.0 / options_.sample_rate_hz;
  const double dwell = static_cast<double>(n) * dt;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 3; ++j) {
    const auto& f = filters_[static_cast<std::size_t>(j)];
    if (f.terms().white > 0.0) {
      cov(j, j) = f.mean_variance(dwell, n);
    } else {
      // No noise model for this axis: the samples' own scatter (needs n ≥ 2).
      double ss = 0.0;
      for (const Eigen::Vector3d& s : acc_samples) ss += (s(j) - mean(j)) * (s(j) - mean(j));
      cov(j, j) = n > 1 ? ss / static_cast<double>(n - 1) / static_cast<double>(n) : 0.0;
    }
  }
  const double g = options_.gravity_mps2 > 0.0 ? options_.gravity_mps2 : ref_body.norm();
  add_mean(mean, cov, g, t_start_s + 0.5 * dwell, dwell);
}

void AccelerometerEkf::add_mean(const Eigen::Vector3d& mean, const Eigen::Matrix3d& mean_cov,
                                double ref_norm, double t_mid_s, double dwell_s) {
  if (!mean.allFinite() || !mean_cov.allFinite() || !(ref_norm > 0.0))
    throw std::invalid_argument("AccelerometerEkf::add_mean: non-finite mean or reference");
  StepData d{mean, mean_cov, ref_norm, t_mid_s, std::max(0.0, dwell_s), Eigen::VectorXd()};
  // The new step, linearised (iteratively) about the filter's own prediction. The bias
  // states are 0 at the start of the first step (B is the bias then) and are carried to
  // each step's middle.
  if (steps_ == 0) t_last_mid_s_ = t_mid_s - 0.5 * d.dwell_s;
  propagate_interval(t_mid_s);
  update(d, std::nullopt);
  d.x_post = x_;
  history_.push_back(std::move(d));
  ++steps_;
  if (options_.relinearize) {
    // Re-run the forward filter over every step kept, each linearised about the newest
    // estimate of θ and that step's previous a-posteriori bias states.
    for (int pass = 0; pass < options_.relinearize_passes; ++pass) {
      const Eigen::VectorXd theta_ref = x_.head<9>();
      x_ = x0_;
      P_ = P0_;
      t_last_mid_s_ = history_.front().t_mid_s - 0.5 * history_.front().dwell_s;
      for (std::size_t i = 0; i < history_.size(); ++i) {
        StepData& h = history_[i];
        propagate_interval(h.t_mid_s);
        Eigen::VectorXd lin = h.x_post;
        lin.head<9>() = theta_ref;
        update(h, lin);
        h.x_post = x_;
      }
    }
  }
  residuals_.clear();
  for (const StepData& h : history_) {
    Eigen::Vector3d c = x_.head<3>();
    if (rw_) c += h.x_post.segment<3>(rw0_);
    if (gm_) c += h.x_post.segment<3>(gm0_);
    residuals_.push_back((P_matrix(x_).inverse() * (h.mean - c)).norm() - h.ref_norm);
  }
}

void AccelerometerEkf::update(const StepData& d, const std::optional<Eigen::VectorXd>& lin) {
  const Eigen::Index n = x_.size();
  const Eigen::VectorXd x_prior = x_;
  const Eigen::MatrixXd P_prior = P_;
  Eigen::VectorXd xi = lin ? *lin : x_prior;
  Eigen::RowVectorXd H(n);
  double R = 0.0;
  Eigen::VectorXd K(n);
  const int iterations = lin ? 1 : std::max(1, options_.iterations);
  for (int it = 0; it < iterations; ++it) {
    // r(x) = |P⁻¹(ȳ − c)| − g, c = B + b_rw + b_gm; analytic gradient (see the header).
    Eigen::Vector3d c = xi.head<3>();
    if (rw_) c += xi.segment<3>(rw0_);
    if (gm_) c += xi.segment<3>(gm0_);
    const Eigen::Matrix3d Pinv = P_matrix(xi).inverse();
    const Eigen::Vector3d v = Pinv * (d.mean - c);
    const double norm = v.norm();
    const Eigen::Vector3d u = v / norm;
    const Eigen::Vector3d w = Pinv * u;  // P symmetric: ∂|v|/∂ȳ = uᵀP⁻¹ = wᵀ
    const double r = norm - d.ref_norm;
    H.setZero();
    H.segment<3>(0) = -w.transpose();
    if (rw_) H.segment<3>(rw0_) = -w.transpose();
    if (gm_) H.segment<3>(gm0_) = -w.transpose();
    for (int j = 0; j < 3; ++j) H(3 + j) = -w(j) * v(j);
    H(6) = -0.5 * (w(0) * v(1) + w(1) * v(0));
    H(7) = -0.5 * (w(0) * v(2) + w(2) * v(0));
    H(8) = -0.5 * (w(1) * v(2) + w(2) * v(1));
    R = w.dot(d.cov * w);
    const double S = (H * P_prior * H.transpose())(0, 0) + R;
    K = P_prior * H.transpose() / S;
    // Linearised about xi: 0 = r(xi) + H (x − xi) + noise.
    const double innovation = -r - (H * (x_prior - xi))(0, 0);
    const Eigen::VectorXd next = x_prior + K * innovation;
    const bool converged = (next - xi).norm() < 1e-14 * (1.0 + xi.norm());
    xi = next;
    if (converged) break;
  }
  x_ = xi;
  // Joseph form keeps P symmetric positive semi-definite in long sessions.
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
  P_ = IKH * P_prior * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

Eigen::Vector3d AccelerometerEkf::bias_drift_mps2() const {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  if (rw_) b += x_.segment<3>(rw0_);
  if (gm_) b += x_.segment<3>(gm0_);
  return b;
}

bool AccelerometerEkf::sigma_below(const calibration::Vector9d& targets) const {
  if (steps_ == 0) return false;
  const calibration::Vector9d s = sigma();
  for (int j = 0; j < 9; ++j)
    if (targets(j) > 0.0 && !(s(j) < targets(j))) return false;
  return true;
}

calibration::TriadEstimate AccelerometerEkf::estimate() const {
  calibration::TriadEstimate e;
  e.identifiable = steps_ > 0;
  if (!e.identifiable) e.reason = "no step added yet";
  e.theta = theta();
  e.covariance = covariance();
  e.sigma = sigma();
  e.estimated.fill(true);
  e.compensation_matrix = P_matrix(x_).inverse();
  e.compensation_bias = x_.head<3>();
  e.rows = steps_;
  // What the steps taught: the information added to the prior's. Directions it has not
  // reached count against the rank (the prior alone would otherwise look "full rank").
  const Eigen::MatrixXd info = covariance().inverse() - P0_inv9_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (info + info.transpose()));
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double max_ev = ev.maxCoeff();
  int rank = 0;
  double min_kept = max_ev;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (max_ev > 0.0 && ev(i) > 1e-9 * max_ev) {
      ++rank;
      min_kept = std::min(min_kept, ev(i));
    }
  e.rank = rank;
  e.condition_number = rank > 0 ? std::sqrt(max_ev / min_kept) : 0.0;
  double ss = 0.0;
  for (double r : residuals_) ss += r * r;
  e.residual_rms =
      residuals_.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(residuals_.size()));
  e.residuals = residuals_;
  e.sigma_from_residuals = false;
  return e;
}

}  // namespace calstand::noise
