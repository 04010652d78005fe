#pragma once
// The identified IEEE 952 terms of one channel as discrete state-space models (the seed's
// second paper: noise terms → shaping filters → states of the Kalman filter).
//
//   state:        x_{k+1} = Φ x_k + w_k,   w_k ~ N(0, Qd)     (one scalar state per term)
//   measurement:  y_k = (signal) + Σ x_k + v_k,   v_k ~ N(0, R)
//
// Per term, for a sample period dt (s), in the channel's unit u (rad/s or m/s²):
//   rate random walk K:  Φ = 1,  Qd = K²·dt                       (Brownian bias, σ² = K²τ/3)
//   bias instability B:  first-order Gauss–Markov, Φ = e^(−dt/T_c),
//                        Qd = σ_gm²·(1 − Φ²)  (stationary variance σ_gm²). A GM process is
//                        not flicker noise; it is matched to it where it matters: its Allan
//                        deviation peaks at τ_B (the τ of the fitted minimum, so T_c = τ_B/u*)
//                        with the flicker floor's value (2 ln2/π)B². u* and the peak factor
//                        come from the closed-form GM Allan variance (gauss_markov_avar).
//   white noise N:       measurement noise R = N²/dt per sample
//   quantization Q:      measurement noise R = 2Q²/dt² per sample (the difference of two iid
//                        angle errors of sd Q); it is not white — over a mean of M samples it
//                        telescopes to 2Q²/(M·dt)², which is what mean_variance() uses
//   ramp R:              deterministic, no state (a calibration bias drift, not noise)
//
// mean_variance(T) gives the variance of the mean of a dwell of duration T from the
// measurement-noise terms plus the within-dwell wander of the state terms about their value
// at the dwell's middle (K²T/12 for the random walk; the GM, slow by construction, adds
// ≈ 0 and is ignored). Pure: no I/O.

#include <Eigen/Core>

#include "calibration/noise/noise_fit.hpp"

namespace calstand::noise {

struct ScalarStateModel {
  double phi = 1.0;  // transition over the interval
  double qd = 0.0;   // process noise variance over the interval
};

// Allan variance of a stationary first-order Gauss–Markov process of variance s² and
// correlation time T at averaging time τ (continuous time):
//   σ²(τ) = (s² T/τ)·[2 − (T/τ)(3 − 4e^(−τ/T) + e^(−2τ/T))]
double gauss_markov_avar(double variance, double corr_time_s, double tau_s);

class ChannelShapingFilter {
 public:
  // From the fitted terms of one channel. Terms that are 0 give no state / no noise.
  explicit ChannelShapingFilter(const NoiseTerms& terms);

  bool has_random_walk() const { return terms_.random_walk > 0.0; }
  bool has_gauss_markov() const { return gm_variance_ > 0.0; }

  // Transitions of the two state terms over an interval dt (any dt ≥ 0: between dwells too).
  ScalarStateModel random_walk(double dt_s) const;
  ScalarStateModel gauss_markov(double dt_s) const;

  double gm_variance() const { return gm_variance_; }        // σ_gm², u²
  double gm_corr_time_s() const { return gm_corr_time_s_; }  // T_c, s

  // Per-sample measurement-noise variance at sample period dt (white + quantization).
  double sample_variance(double dt_s) const;
  // Variance of the mean of a dwell of duration T_s (see the header comment), u².
  double mean_variance(double dwell_s, std::size_t samples) const;

  const NoiseTerms& terms() const { return terms_; }

 private:
  NoiseTerms terms_;
  double gm_variance_ = 0.0;
  double gm_corr_time_s_ = 0.0;
};

}  // namespace calstand::noise
