#include "tools/standcal/random_walk_check.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

namespace calstand::standcal {

namespace {

constexpr double kFlicker = 2.0 * std::numbers::ln2 / std::numbers::pi;  // σ² = kFlicker·B²

// The fitted σ² of every term but K at τ.
double rest_avar(const noise::NoiseTerms& t, double tau_s) {
  noise::NoiseTerms rest = t;
  rest.random_walk = 0.0;
  return noise::model_avar(rest, tau_s);
}

// The number of τ of the curve at which K²τ/3 is the largest fitted term.
int points_dominated(const noise::AllanCurve& curve, const noise::NoiseTerms& t) {
  const double K = t.random_walk;
  int n = 0;
  for (const noise::AllanPoint& p : curve.points) {
    const double tau = p.tau_s;
    const double rw = K * K * tau / 3.0;
    const double others[] = {
        3.0 * t.quantization * t.quantization / (tau * tau), t.white * t.white / tau,
        kFlicker * t.bias_instability * t.bias_instability, t.ramp * t.ramp * tau * tau / 2.0};
    if (rw > 0.0 && rw >= *std::max_element(std::begin(others), std::end(others))) ++n;
  }
  return n;
}

}  // namespace

RandomWalkCheck check_random_walk(const noise::AllanCurve& curve, const noise::NoiseFit& fit) {
  RandomWalkCheck c;
  if (curve.points.empty()) {
    c.resolved = false;
    return c;
  }
  const noise::AllanPoint& last = curve.points.back();
  c.tau_max_s = last.tau_s;
  const double K = fit.terms.random_walk;
  c.resolved = fit.resolved[3] && K > 0.0 && K >= 2.0 * fit.sigma[3] &&
               points_dominated(curve, fit.terms) >= 2;
  if (c.resolved) return c;
  c.upper_bound = std::sqrt(3.0 / last.tau_s) * last.adev_upper;
  // Where upper_bound²·τ/3 overtakes the rest (white noise, bias instability; the ramp and
  // quantization left out: neither hides a walk at long τ the way these two do).
  noise::NoiseTerms rest = fit.terms;
  rest.quantization = rest.ramp = 0.0;
  double tau_cross = last.tau_s;
  const double Kb2 = c.upper_bound * c.upper_bound;
  if (Kb2 > 0.0) {
    double tau = curve.points.front().tau_s;
    while (tau < 1e12 && Kb2 * tau / 3.0 < rest_avar(rest, tau)) tau *= 1.02;
    tau_cross = tau;
  }
  c.tau_needed_s = 4.0 * std::max(tau_cross, last.tau_s);
  c.record_needed_s = 4.0 * c.tau_needed_s;
  return c;
}

}  // namespace calstand::standcal
