#pragma once
// Seeded synthetic IMU rate streams with known IEEE 952 terms, for the noise tests and the
// benchmark. Each term is generated so that its Allan variance is the model's term:
//   Q: the integrated signal (angle) carries iid errors of sd Q → σ² = 3Q²/τ² exactly;
//   N: white rate samples of sd N·√f_s → σ² = N²/τ exactly;
//   B: flicker noise, Kasdin's fractional-difference filter (1 − z⁻¹)^(−1/2) on white
//      innovations of sd B (FFT convolution). Its one-sided PSD tends to B²/(π f), i.e.
//      h₋₁ = B²/π, and flicker FM has σ² = 2 ln2 · h₋₁ = (2 ln2/π) B² — the model's term;
//   K: random walk with increments of sd K·√τ0 → σ² → K²τ/3 for m ≫ 1;
//   R: the deterministic ramp R·t → σ² = R²τ²/2 exactly.
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <unsupported/Eigen/FFT>
#include <vector>

namespace calstand::noise::synth {

struct TrueTerms {
  double Q = 0.0, N = 0.0, B = 0.0, K = 0.0, R = 0.0;
};

inline std::vector<double> flicker(std::size_t n, double innovation_sd, std::mt19937_64& rng) {
  std::size_t L = 1;
  while (L < 2 * n) L <<= 1;
  std::normal_distribution<double> g(0.0, innovation_sd);
  std::vector<double> w(L, 0.0), h(L, 0.0);
  for (std::size_t i = 0; i < n; ++i) w[i] = g(rng);
  h[0] = 1.0;
  for (std::size_t k = 1; k < n; ++k)
    h[k] = h[k - 1] * (0.5 + static_cast<double>(k) - 1.0) / static_cast<double>(k);
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> W, H;
  fft.fwd(W, w);
  fft.fwd(H, h);
  for (std::size_t i = 0; i < W.size(); ++i) W[i] *= H[i];
  std::vector<double> out;
  fft.inv(out, W);
  out.resize(n);
  return out;
}

inline std::vector<double> synthesize(const TrueTerms& t, std::size_t n, double rate_hz,
                                      std::uint64_t seed, double offset = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double tau0 = 1.0 / rate_hz;
  std::vector<double> y(n, offset);
  if (t.N > 0.0)
    for (double& v : y) v += t.N * std::sqrt(rate_hz) * g(rng);
  if (t.Q > 0.0) {
    double e_prev = t.Q * g(rng);
    for (double& v : y) {
      const double e = t.Q * g(rng);
      v += (e - e_prev) / tau0;
      e_prev = e;
    }
  }
  if (t.K > 0.0) {
    double b = 0.0;
    for (double& v : y) {
      v += b;
      b += t.K * std::sqrt(tau0) * g(rng);
    }
  }
  if (t.R > 0.0)
    for (std::size_t i = 0; i < n; ++i) y[i] += t.R * static_cast<double>(i) * tau0;
  if (t.B > 0.0) {
    const std::vector<double> f = flicker(n, t.B, rng);
    for (std::size_t i = 0; i < n; ++i) y[i] += f[i];
  }
  return y;
}

}  // namespace calstand::noise::synth
