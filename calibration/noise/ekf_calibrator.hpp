#pragma once
// Sequential calibration of the accelerometer triad by an (iterated) extended Kalman filter,
// step by step, with the identified noise terms as shaping-filter states (docs/noise-and-ekf.md;
// the seed's second paper). The state covariance is the live sigma the daemon shows after every
// step.
//
// Model (docs/calibration.md; scalar method): I + M = P·U, P = I + S symmetric, and at rest
//   |P⁻¹ (y − B − b(t))| = |f| = g          (f = A·[0, 0, g], only its norm is used)
// State x = [θ (9) | b_rw (3) | b_gm (3)]:
//   θ = bias x,y,z | scale_error e_x,e_y,e_z | nonorthogonality p_xy,p_xz,p_yz (the order of
//       calibration::kParameterNames; S_jj = e_j, S_jk = p_jk/2), constant;
//   b_rw: rate random walk per axis (present when a K > 0 is given), Φ = 1, Qd = K²Δt;
//   b_gm: first-order Gauss–Markov per axis for the bias instability (B > 0 with its τ),
//         see shaping_filter.hpp. b_rw is 0 at the first step's start: B is the bias then.
// Measurement per finished static step: the step mean ȳ of its n samples, and the implicit
// scalar equation r(x, ȳ) = |P⁻¹(ȳ − B − b)| − g = 0, linearised in x; the noise of ȳ enters
// through ∂r/∂ȳ: R_r = wᵀ R_ȳ w, w = P⁻¹u, u = P⁻¹(ȳ − B − b)/|…|. R_ȳ per axis is the
// shaping filters' mean_variance(T, n) (white N²/T, quantization 2Q²/T², random-walk wander
// about the mid-step value K²T/12); an axis without a white term uses the sample scatter/n.
// Between steps the states are propagated from one step's middle to the next one's.
// Not modelled: the mean's within-dwell wander (K²T/12) is correlated with the increments
// to the neighbouring mid-points (±K²T/8); ignoring it leaves the bias sigma ~10–20 %
// optimistic under a strong random walk (docs/noise-and-ekf.md).
// Each update is iterated (Gauss–Newton on the step, `iterations` times). That alone leaves
// the end point off batch least squares by up to ~1–2σ here: early steps stay linearised
// about early, poor estimates (an error ~ΔB²/g per step with ΔB the bias still unknown).
// With `relinearize` (default) every add_step then re-runs the forward filter over all steps
// kept (a few dozen 3-vectors), each linearised about the newest θ and its own previous
// bias states — the forward pass of an iterated Kalman smoother. The state is still carried
// step by step and the covariance is still the filter's; the end point then agrees with
// batch least squares to a small fraction of σ (docs/noise-and-ekf.md shows both variants).
//
// Units: SI (m/s², dimensionless, s). Pure: no I/O, no clock — times come in as arguments.
//
// How the daemon uses it (daemon/live_estimate.*), once per session: after every finished
// static step (rate steps are skipped: the accelerometer reads centripetal terms there) it
// calls add_mean() with the step's mean, its covariance (the larger of [imu.noise]'s N²/T and
// the step's own scatter/n per axis) and the reference A_encoder·[0, 0, g], so a resumed
// session rebuilds the same filter from positions.csv; estimate() gives the live theta and
// sigma, sigma_below(targets) the plan's early stop. add_step() takes the raw samples instead
// (the convergence study uses it).
// add_step throws std::invalid_argument on an empty step or non-finite samples; the daemon
// logs it and skips the step (the filter state is unchanged).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "calibration/noise/noise_fit.hpp"
#include "calibration/noise/shaping_filter.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::noise {

struct EkfOptions {
  double sample_rate_hz = 0.0;            // of the samples passed to add_step (required)
  double gravity_mps2 = 0.0;              // |f|; 0: use |ref_body| of each step
  std::array<NoiseTerms, 3> acc_noise{};  // per axis; zeros: no shaping states, sample scatter
  bool shaping_states = true;             // augment b_rw / b_gm where the terms call for them
  // Prior 1σ of θ (the filter starts at θ = 0, the nominal sensor).
  double prior_sigma_bias_mps2 = 1.0;
  double prior_sigma_scale = 0.1;
  double prior_sigma_pair = 0.1;
  int iterations = 4;       // Gauss–Newton iterations of each update (1 = plain EKF)
  bool relinearize = true;  // re-run the steps kept about the newest estimate
  int relinearize_passes = 2;
};

class AccelerometerEkf {
 public:
  explicit AccelerometerEkf(const EkfOptions& options);  // throws std::invalid_argument

  // One finished static step: its raw samples and the reference specific force in body axes.
  void add_step(const std::vector<Eigen::Vector3d>& acc_samples, const Eigen::Vector3d& ref_body,
                double t_start_s);
  // The same from a mean already formed: ȳ, its covariance, |f|, the step's middle and length.
  void add_mean(const Eigen::Vector3d& mean_mps2, const Eigen::Matrix3d& mean_cov,
                double ref_norm_mps2, double t_mid_s, double dwell_s);

  int steps() const { return steps_; }
  calibration::Vector9d theta() const { return x_.head<9>(); }
  calibration::Matrix9d covariance() const { return P_.topLeftCorner<9, 9>(); }
  calibration::Vector9d sigma() const { return covariance().diagonal().cwiseSqrt(); }
  Eigen::Vector3d bias_drift_mps2() const;  // b_rw + b_gm now (0 without shaping states)
  std::size_t state_size() const { return static_cast<std::size_t>(x_.size()); }

  // True when every sigma with a positive target is below it (and at least one step was added).
  bool sigma_below(const calibration::Vector9d& targets) const;

  // The live result in the calibration core's shape (result.json keys, docs/formats.md):
  // theta/sigma/covariance, compensation P⁻¹ and B, rows = steps, rank and condition number
  // of the information the steps added (P⁻¹ − P₀⁻¹), residual_rms of the step residuals.
  calibration::TriadEstimate estimate() const;

 private:
  struct StepData {
    Eigen::Vector3d mean;
    Eigen::Matrix3d cov;
    double ref_norm;
    double t_mid_s;
    double dwell_s;
    Eigen::VectorXd x_post;  // state after this step's update (latest pass)
  };
  Eigen::Matrix3d P_matrix(const Eigen::VectorXd& x) const;
  void propagate_interval(double t_mid_s);  // from t_last_mid_s_ to t_mid_s
  // Measurement update with step d, linearised about lin (or iterated from the prediction).
  void update(const StepData& d, const std::optional<Eigen::VectorXd>& lin);

  EkfOptions options_;
  std::array<ChannelShapingFilter, 3> filters_;
  bool rw_ = false, gm_ = false;
  int rw0_ = -1, gm0_ = -1;  // first index of b_rw / b_gm in x
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  Eigen::MatrixXd P0_inv9_;  // prior information of θ
  Eigen::VectorXd x0_;
  Eigen::MatrixXd P0_;
  std::vector<StepData> history_;
  double t_last_mid_s_ = 0.0;
  int steps_ = 0;
  std::vector<double> residuals_;  // a-posteriori r of every step, m/s²
};

}  // namespace calstand::noise
