// Shaping filters of the IEEE 952 terms; see shaping_filter.hpp.
#include "calibration/noise/shaping_filter.hpp"

#include <cmath>
#include <numbers>

namespace calstand::noise {
namespace {

// f(u) = σ²_GM(τ)/s² with u = τ/T.
double gm_shape(double u) {
  return (1.0 / u) * (2.0 - (1.0 / u) * (3.0 - 4.0 * std::exp(-u) + std::exp(-2.0 * u)));
}

struct GmPeak {
  double u = 0.0, f = 0.0;
};

// Maximum of gm_shape by golden-section search on [0.1, 20] (unimodal there).
GmPeak gm_peak() {
  static const GmPeak peak = [] {
    double a = 0.1, b = 20.0;
    const double r = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int i = 0; i < 200; ++i) {
      const double c = b - r * (b - a), d = a + r * (b - a);
      if (gm_shape(c) > gm_shape(d))
        b = d;
      else
        a = c;
    }
    const double u = 0.5 * (a + b);
    return GmPeak{u, gm_shape(u)};
  }();
  return peak;
}

}  // namespace

double gauss_markov_avar(double variance, double corr_time_s, double tau_s) {
  return variance * gm_shape(tau_s / corr_time_s);
}

ChannelShapingFilter::ChannelShapingFilter(const NoiseTerms& terms) : terms_(terms) {
  if (terms.bias_instability > 0.0 && terms.bias_instability_tau_s > 0.0) {
    const GmPeak p = gm_peak();
    const double flicker = 2.0 * std::numbers::ln2 / std::numbers::pi * terms.bias_instability *
                           terms.bias_instability;
    gm_variance_ = flicker / p.f;
    gm_corr_time_s_ = terms.bias_instability_tau_s / p.u;
  }
}

ScalarStateModel ChannelShapingFilter::random_walk(double dt_s) const {
  return {1.0, terms_.random_walk * terms_.random_walk * dt_s};
}

ScalarStateModel ChannelShapingFilter::gauss_markov(double dt_s) const {
  if (!has_gauss_markov()) return {0.0, 0.0};
  const double phi = std::exp(-dt_s / gm_corr_time_s_);
  return {phi, gm_variance_ * (1.0 - phi * phi)};
}

double ChannelShapingFilter::sample_variance(double dt_s) const {
  return terms_.white * terms_.white / dt_s +
         2.0 * terms_.quantization * terms_.quantization / (dt_s * dt_s);
}

double ChannelShapingFilter::mean_variance(double dwell_s, std::size_t samples) const {
  if (dwell_s <= 0.0 || samples == 0) return 0.0;
  const double white = terms_.white * terms_.white / dwell_s;
  const double quant = 2.0 * terms_.quantization * terms_.quantization / (dwell_s * dwell_s);
  const double walk = terms_.random_walk * terms_.random_walk * dwell_s / 12.0;
  return white + quant + walk;
}

}  // namespace calstand::noise
