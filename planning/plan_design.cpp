#include "planning/plan_design.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "calibration/attitude.hpp"
#include "calibration/observations.hpp"
#include "calibration/reference.hpp"
#include "calibration/scalar_regressors.hpp"
#include "config/make_stand_chain.hpp"
#include "planning/plan_json.hpp"
#include "planning/plan_limits.hpp"

namespace calstand::plans {

namespace {

using Row = Eigen::Matrix<double, 9, 1>;
using Info = Eigen::Matrix<double, 9, 9>;
using calibration::Vector9d;

constexpr double kTargetSlack = 1.0 + 1e-9;  // a sigma equal to its target meets it
constexpr double kLoosestBudgetTarget = 0.01;

struct Candidate {
  StepKind kind = StepKind::static_step;
  std::vector<double> angles_deg;  // every axis; a spin's own axis is left open in the plan
  int rate_axis = -1;
  double rate_dps = 0.0;
  int revolutions = 0;
  // Rows at 1 s of averaging, SI parameters divided by their targets: T·r·rᵀ is the step's
  // information (Model in the header).
  Row acc = Row::Zero(), gyro = Row::Zero();
  double acquire_s = 0.0;   // rate steps: the revolutions (static: the dwell, chosen later)
  double overhead_s = 0.0;  // settling, and a spin's spin-up and braking
};

// [x̄, |x|·quadratic terms of x̄]: ∂(|x|·z)/∂θ of the scalar observation z for θ in SI.
Row si_row(const Eigen::Vector3d& x) {
  const double r = x.norm();
  Row row = calibration::scalar_regressor_row(x / r).transpose();
  row.tail<6>() *= r;
  return row;
}

// Angles of one axis a grid step apart, inside its travel.
std::vector<double> axis_grid(const TravelAxis& a, double step_deg) {
  std::vector<double> out;
  if (a.continuous || a.max_deg - a.min_deg >= 360.0) {
    for (double v = -180.0; v < 180.0 - 1e-9; v += step_deg) out.push_back(v);
  } else {
    for (double v = std::ceil(a.min_deg / step_deg) * step_deg; v <= a.max_deg + 1e-9;
         v += step_deg)
      out.push_back(v);
  }
  return out;
}

// Every combination of the axes' grids (the spinning axis, if any, held at 0).
std::vector<std::vector<double>> attitude_grid(const std::vector<TravelAxis>& axes, double step_deg,
                                               int fixed_axis) {
  std::vector<std::vector<double>> out{{}};
  for (size_t k = 0; k < axes.size(); ++k) {
    const std::vector<double> g =
        static_cast<int>(k) == fixed_axis ? std::vector<double>{0.0} : axis_grid(axes[k], step_deg);
    std::vector<std::vector<double>> next;
    for (const auto& head : out)
      for (double v : g) {
        next.push_back(head);
        next.back().push_back(v);
      }
    out = std::move(next);
  }
  return out;
}

struct Stand {
  const config::StandConfig& config;
  calibration::StandChain chain;
  std::vector<TravelAxis> axes;
  double g = 0.0;
  Eigen::Vector3d earth_enu;
  bool can_spin = false;
  double fastest_radps = 0.0;
};

bool axis_can_spin(const config::StandConfig& s, size_t k) {
  const auto& a = s.table.axes[k];
  return a.rate.has_value() && a.max_rate_dps >= kMinRateDps;
}

// The share of a vector row's information a static step's Earth-rate row gives the gyroscope,
// as the search models it (calibration/observations.hpp has the core's rule): a mean that
// resolves Earth rate enters as a norm row (1); one that does not, through the squared norm,
// whose variance 4σ²|x|² + 6σ⁴ (isotropic noise σ per axis) leaves 1/(1 + 1.5 σ²/|x|²) of it.
// The core may still leave the squared rows out (its second-order limit): check_plan, which
// asks the core, has the last word, and the search repeats with tighter targets if it finds a
// sigma above its target.
double static_gyro_weight(const Stand& s, double sigma_mean_radps, bool squared_rows) {
  const double r = sigma_mean_radps / calibration::kEarthRate_radps;
  if (!s.can_spin || r <= calibration::kResolvedFraction) return 1.0;
  return squared_rows ? 1.0 / (1.0 + 1.5 * r * r) : 0.0;
}

std::vector<Candidate> static_candidates(const Stand& s, const DesignRequest& r,
                                         const Vector9d& acc_t, const Vector9d& gyro_t) {
  const double step = s.axes.size() >= 3 ? 30.0 : 15.0;
  std::vector<Candidate> out;
  for (auto& angles : attitude_grid(s.axes, step, -1)) {
    Candidate c;
    c.angles_deg = angles;
    const Eigen::Matrix3d A = s.chain.dcm(angles);
    c.acc = si_row(A * Eigen::Vector3d(0, 0, s.g)).cwiseProduct(acc_t) / r.noise.acc_mps2_per_rthz;
    c.gyro = si_row(A * s.earth_enu).cwiseProduct(gyro_t) / r.noise.gyro_radps_per_rthz;
    c.overhead_s = r.settle_s;
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<Candidate> spin_candidates(const Stand& s, const DesignRequest& r,
                                       const Vector9d& gyro_t) {
  std::vector<Candidate> out;
  const TravelOptions travel_options;
  for (size_t k = 0; k < s.axes.size(); ++k) {
    if (!axis_can_spin(s.config, k)) continue;
    const TravelAxis& a = s.axes[k];
    for (auto& angles : attitude_grid(s.axes, 30.0, static_cast<int>(k))) {
      const Eigen::Matrix3d A = s.chain.dcm(angles);
      for (double fraction : {1.0, 0.5, 0.25}) {
        const double v = a.max_rate_dps * fraction;
        if (v < kMinRateDps) continue;
        for (double sign : {1.0, -1.0}) {
          const Eigen::Vector3d spin = s.chain.spin_axis_body(angles, static_cast<int>(k)) *
                                       (sign * v * calibration::kDegToRad);
          const Eigen::Vector3d x =
              calibration::rate_step_reference_body_radps(A, spin, s.config.site.latitude_deg);
          for (int n = 1; n <= 4; ++n) {
            const double T = n * 360.0 / v;
            if (T > kMaxDwellS) break;
            if (!a.continuous &&
                std::abs(spin_travel_deg(sign * v, n, r.settle_s, a.max_accel_dps2,
                                         travel_options.rate_margin_s)) > a.max_deg - a.min_deg)
              break;
            Candidate c;
            c.kind = StepKind::rate_step;
            c.angles_deg = angles;
            c.rate_axis = static_cast<int>(k);
            c.rate_dps = sign * v;
            c.revolutions = n;
            c.gyro = si_row(x).cwiseProduct(gyro_t) / r.noise.gyro_radps_per_rthz;
            c.acquire_s = T;
            c.overhead_s = r.settle_s + 2.0 * v / a.max_accel_dps2;
            out.push_back(std::move(c));
          }
        }
      }
    }
  }
  return out;
}

// diag of the inverse, +inf where the information is singular.
Vector9d inverse_diagonal(const Info& M) {
  Eigen::LDLT<Info> ldlt(M);
  Vector9d d = Vector9d::Constant(std::numeric_limits<double>::infinity());
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * M.trace())) return d;
  return ldlt.solve(Info::Identity()).diagonal();
}

// --- accelerometer: N static attitudes by Fedorov exchange, then their dwells ---------------

// The criterion the exchange minimises: the worst target-normalised variance (what sets the
// dwell), with the mean as a tie-break so that the other parameters improve too.
double minimax(const Vector9d& diag) { return diag.maxCoeff() + 1e-3 * diag.mean(); }

// diag((W + r rᵀ)⁻¹) from W⁻¹ (Sherman–Morrison).
Vector9d diag_with(const Info& Winv, const Row& r) {
  const Row u = Winv * r;
  return Winv.diagonal() - u.cwiseAbs2() / (1.0 + r.dot(u));
}

// Indices into `rows` of n rows minimising `minimax` of (Σ r rᵀ)⁻¹: greedy start, then
// exchange passes (each row swapped for the candidate that lowers the criterion most).
std::vector<int> exchange_design(const std::vector<Row>& rows, int n) {
  const int C = static_cast<int>(rows.size());
  double scale = 0.0;
  for (const Row& r : rows) scale = std::max(scale, r.squaredNorm());
  Info M = Info::Identity() * (1e-9 * scale);  // a prior too weak to matter, so M⁻¹ exists
  std::vector<int> chosen;
  std::vector<char> used(C, 0);
  for (int step = 0; step < n; ++step) {
    const Info Minv = M.inverse();
    int best = -1;
    double best_value = std::numeric_limits<double>::infinity();
    for (int c = 0; c < C; ++c) {
      if (used[c]) continue;
      const double v = minimax(diag_with(Minv, rows[c]));
      if (v < best_value) best_value = v, best = c;
    }
    chosen.push_back(best);
    used[best] = 1;
    M += rows[best] * rows[best].transpose();
  }
  for (int pass = 0; pass < 20; ++pass) {
    bool improved = false;
    for (int& i : chosen) {
      const Info without = M - rows[i] * rows[i].transpose();
      const Info Winv = without.inverse();
      const double current = minimax(diag_with(Winv, rows[i]));
      int best = -1;
      double best_value = current * (1.0 - 1e-9);
      for (int c = 0; c < C; ++c) {
        if (used[c]) continue;
        const double v = minimax(diag_with(Winv, rows[c]));
        if (v < best_value) best_value = v, best = c;
      }
      if (best < 0) continue;
      used[i] = 0;
      used[best] = 1;
      i = best;
      M = without + rows[best] * rows[best].transpose();
      improved = true;
    }
    if (!improved) break;
  }
  return chosen;
}

// Dwells d_i of the chosen rows with max diag((Σ d_i r rᵀ)⁻¹) ≤ 1 at a small Σ(d_i): equal
// dwells, or weights from a multiplicative iteration on Σ diag^p (p = 16, close to the
// maximum but smooth), each scaled until the worst parameter meets its target; the shorter.
std::vector<double> design_dwells(const std::vector<Row>& rows, const std::vector<int>& chosen) {
  const size_t n = chosen.size();
  auto info = [&](const std::vector<double>& d) {
    Info M = Info::Zero();
    for (size_t i = 0; i < n; ++i) M += d[i] * rows[chosen[i]] * rows[chosen[i]].transpose();
    return M;
  };
  auto scaled = [&](std::vector<double> d) {
    const double need = inverse_diagonal(info(d)).maxCoeff();  // × need reaches every target
    // The floor and the rounding up (0.1 s, for a plan a person reads) only add information.
    for (double& v : d) v = std::ceil(std::max(kMinDesignDwellS, v * need) * 10.0 - 1e-9) / 10.0;
    return d;
  };
  std::vector<double> w(n, 1.0 / static_cast<double>(n));
  const std::vector<double> uniform = scaled(w);
  constexpr double kP = 16.0;
  for (int it = 0; it < 300; ++it) {
    const Info Minv = info(w).inverse();
    const Vector9d diag = Minv.diagonal();
    const Vector9d focus = (diag / diag.maxCoeff()).array().pow(kP - 1.0);
    double sum = 0.0;
    std::vector<double> next(n);
    for (size_t i = 0; i < n; ++i)
      sum += next[i] = w[i] * std::sqrt((Minv * rows[chosen[i]]).cwiseAbs2().dot(focus));
    for (size_t i = 0; i < n; ++i) w[i] = next[i] / sum;
  }
  const std::vector<double> weighted = scaled(w);
  const auto total = [](const std::vector<double>& d) {
    return std::accumulate(d.begin(), d.end(), 0.0);
  };
  return total(weighted) < total(uniform) ? weighted : uniform;
}

// --- order ---------------------------------------------------------------------------------

double move_s(const Stand& s, const std::vector<double>& from, const std::vector<double>& to,
              int skip_axis) {
  double t = 0.0;
  for (size_t k = 0; k < s.axes.size(); ++k) {
    if (static_cast<int>(k) == skip_axis) continue;
    double d = to[k] - from[k];
    if (s.axes[k].continuous) d = std::remainder(d, 360.0);
    t = std::max(t, move_duration_s(std::abs(d), s.axes[k].max_rate_dps, s.axes[k].max_accel_dps2));
  }
  return t;
}

// A tour through `steps` from `start`: nearest neighbour, then 2-opt on the move times.
std::vector<Candidate> order_statics(const Stand& s, std::vector<Candidate> steps,
                                     const std::vector<double>& start) {
  std::vector<Candidate> tour;
  std::vector<double> at = start;
  while (!steps.empty()) {
    auto next = std::min_element(steps.begin(), steps.end(), [&](const auto& a, const auto& b) {
      return move_s(s, at, a.angles_deg, -1) < move_s(s, at, b.angles_deg, -1);
    });
    at = next->angles_deg;
    tour.push_back(std::move(*next));
    steps.erase(next);
  }
  const size_t n = tour.size();
  auto pos = [&](size_t i) -> const std::vector<double>& {
    return i == 0 ? start : tour[i - 1].angles_deg;
  };
  for (int pass = 0; pass < 50; ++pass) {
    bool improved = false;
    for (size_t i = 0; i + 1 < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        // Reverse tour[i..j]: the edges (i-1 → i) and (j → j+1) become (i-1 → j), (i → j+1).
        const double before =
            move_s(s, pos(i), tour[i].angles_deg, -1) +
            (j + 1 < n ? move_s(s, tour[j].angles_deg, tour[j + 1].angles_deg, -1) : 0.0);
        const double after =
            move_s(s, pos(i), tour[j].angles_deg, -1) +
            (j + 1 < n ? move_s(s, tour[i].angles_deg, tour[j + 1].angles_deg, -1) : 0.0);
        if (after < before - 1e-9) {
          std::reverse(tour.begin() + static_cast<long>(i),
                       tour.begin() + static_cast<long>(j) + 1);
          improved = true;
        }
      }
    if (!improved) break;
  }
  return tour;
}

// Spins nearest first; on a limited axis the direction alternates, so that its cable wrap
// unwinds.
std::vector<Candidate> order_spins(const Stand& s, std::vector<Candidate> spins,
                                   std::vector<double> at) {
  std::vector<Candidate> out;
  int last_axis = -1;
  double last_sign = 0.0;
  while (!spins.empty()) {
    auto cost = [&](const Candidate& c) {
      const bool same_way = c.rate_axis == last_axis && c.rate_dps * last_sign > 0 &&
                            !s.axes[static_cast<size_t>(c.rate_axis)].continuous;
      return move_s(s, at, c.angles_deg, c.rate_axis) + (same_way ? 1e6 : 0.0);
    };
    auto next = std::min_element(spins.begin(), spins.end(),
                                 [&](const auto& a, const auto& b) { return cost(a) < cost(b); });
    at = next->angles_deg;
    last_axis = next->rate_axis;
    last_sign = next->rate_dps;
    out.push_back(std::move(*next));
    spins.erase(next);
  }
  return out;
}

// --- gyroscope: greedy on target excess per second, then pruning ----------------------------

double excess(const Vector9d& diag) { return diag.cwiseMax(1.0).sum(); }

bool meets(const Info& M) { return inverse_diagonal(M).maxCoeff() <= kTargetSlack; }

// A step's stand time without its move: what the greedy search weighs information against.
double cost_s(const Candidate& c) { return c.overhead_s + c.acquire_s; }

Info gyro_info(const Info& base, const std::vector<const Candidate*>& picks) {
  Info M = base;
  for (const Candidate* c : picks) M += c->acquire_s * c->gyro * c->gyro.transpose();
  return M;
}

std::optional<std::vector<const Candidate*>> design_gyro(
    const Info& base, const std::vector<const Candidate*>& options) {
  double scale = 0.0;
  for (const Candidate* o : options) scale = std::max(scale, o->acquire_s * o->gyro.squaredNorm());
  if (scale <= 0.0) return std::nullopt;
  // A prior far below the targets' information (1 in these units), so that M⁻¹ exists and
  // no target counts as met by it.
  const Info ridge = Info::Identity() * 1e-6;
  std::vector<const Candidate*> picks;
  Info M = base + ridge;
  while (!meets(M - ridge)) {
    if (picks.size() > 500) return std::nullopt;
    const Info Minv = M.inverse();
    const Vector9d diag = Minv.diagonal();
    const double now = excess(diag);
    const Candidate* best = nullptr;
    double best_rate = 0.0;
    for (const Candidate* o : options) {
      const double T = o->acquire_s;
      const Row u = Minv * o->gyro;
      const Vector9d after = diag - (T / (1.0 + T * o->gyro.dot(u))) * u.cwiseAbs2();
      const double rate = (now - excess(after)) / cost_s(*o);
      if (rate > best_rate) best_rate = rate, best = o;
    }
    if (!best) return std::nullopt;
    picks.push_back(best);
    M += best->acquire_s * best->gyro * best->gyro.transpose();
  }
  // Remove what the targets do not need, the costliest first.
  std::sort(picks.begin(), picks.end(),
            [](const Candidate* a, const Candidate* b) { return cost_s(*a) > cost_s(*b); });
  for (size_t i = 0; i < picks.size();) {
    std::vector<const Candidate*> without = picks;
    without.erase(without.begin() + static_cast<long>(i));
    if (meets(gyro_info(base, without)))
      picks = std::move(without);
    else
      ++i;
  }
  // Fewer revolutions where the targets still hold: the same setup, one turn less.
  for (const Candidate*& p : picks) {
    while (p->kind == StepKind::rate_step && p->revolutions > 1) {
      const Candidate* fewer = nullptr;
      for (const Candidate* o : options)
        if (o->kind == StepKind::rate_step && o->rate_axis == p->rate_axis &&
            o->rate_dps == p->rate_dps && o->angles_deg == p->angles_deg &&
            o->revolutions == p->revolutions - 1)
          fewer = o;
      if (!fewer) break;
      const Candidate* keep = p;
      p = fewer;
      if (!meets(gyro_info(base, picks))) {
        p = keep;
        break;
      }
    }
  }
  return picks;
}

// --- the whole plan ------------------------------------------------------------------------

PlanStep to_step(const Stand& s, const Candidate& c, std::optional<double> dwell_s) {
  PlanStep p;
  p.kind = c.kind;
  for (size_t k = 0; k < s.axes.size(); ++k)
    if (static_cast<int>(k) != c.rate_axis) p.angles_deg[s.axes[k].name] = c.angles_deg[k];
  if (c.kind == StepKind::rate_step) {
    p.rate_axis = s.axes[static_cast<size_t>(c.rate_axis)].name;
    p.rate_dps = c.rate_dps;
    p.revolutions = c.revolutions;
  }
  p.dwell_s = dwell_s;
  return p;
}

// What one design_plan call carries between its searches. Exchange designs by attitude count
// depend on the targets' ratios only, which stay the same through the call (its rounds and its
// budget bisection scale all targets). squared_statics turns off once check_plan shows the
// core leaving the squared static rows out (its second-order limit) for a design.
struct SearchState {
  std::map<int, std::vector<int>> by_count;
  bool squared_statics = true;
};

std::string unobservable_reason(const char* triad, const std::vector<Candidate>& cands, bool acc) {
  Info M = Info::Zero();
  for (const auto& c : cands) M += (acc ? c.acc : c.gyro) * (acc ? c.acc : c.gyro).transpose();
  Eigen::SelfAdjointEigenSolver<Info> eig(M);
  int rank = 0;
  for (int i = 0; i < 9; ++i) rank += eig.eigenvalues()(i) > 1e-10 * eig.eigenvalues().maxCoeff();
  return std::string("no step this stand can make observes every ") + triad + " parameter (rank " +
         std::to_string(rank) + " of 9 with every candidate together)";
}

std::variant<Plan, DesignFailure> design_once(const Stand& s, const DesignRequest& r,
                                              const Vector9d& acc_t, const Vector9d& gyro_t,
                                              SearchState& cache, int* candidate_count) {
  const std::vector<Candidate> statics = static_candidates(s, r, acc_t, gyro_t);
  const std::vector<Candidate> spins =
      r.gyroscope ? spin_candidates(s, r, gyro_t) : std::vector<Candidate>{};
  *candidate_count = static_cast<int>(statics.size() + spins.size());
  const std::vector<double> zero(s.axes.size(), 0.0);

  // Accelerometer: an exchange design for every count N, each with its stand time.
  struct StaticDesign {
    double stand_s = 0.0;
    std::vector<Candidate> steps;
  };
  std::vector<StaticDesign> acc_designs;
  if (r.accelerometer) {
    std::vector<Row> rows;
    for (const auto& c : statics) rows.push_back(c.acc);
    if (inverse_diagonal([&] {
          Info M = Info::Zero();
          for (const Row& x : rows) M += x * x.transpose();
          return M;
        }())
            .maxCoeff() == std::numeric_limits<double>::infinity())
      return DesignFailure{unobservable_reason("accelerometer", statics, true)};
    double best_s = std::numeric_limits<double>::infinity();
    const int n_max = std::min<int>(static_cast<int>(rows.size()), 40);
    for (int n = 9; n <= n_max; ++n) {
      auto cached = cache.by_count.find(n);
      if (cached == cache.by_count.end())
        cached = cache.by_count.emplace(n, exchange_design(rows, n)).first;
      const std::vector<int>& chosen = cached->second;
      const std::vector<double> dwells = design_dwells(rows, chosen);
      StaticDesign d;
      for (int i : chosen) d.steps.push_back(statics[static_cast<size_t>(i)]);
      for (size_t i = 0; i < d.steps.size(); ++i) d.steps[i].acquire_s = dwells[i];
      d.steps = order_statics(s, std::move(d.steps), zero);
      std::vector<double> at = zero;
      for (const auto& c : d.steps) {
        d.stand_s += move_s(s, at, c.angles_deg, -1) + c.overhead_s + c.acquire_s;
        at = c.angles_deg;
      }
      best_s = std::min(best_s, d.stand_s);
      acc_designs.push_back(std::move(d));
      // Each more attitude costs a settle: past a few beyond the optimum it only grows.
      if (n > 12 && acc_designs.back().stand_s > 1.5 * best_s) break;
    }
    std::sort(acc_designs.begin(), acc_designs.end(),
              [](const StaticDesign& x, const StaticDesign& y) { return x.stand_s < y.stand_s; });
  } else {
    acc_designs.push_back({});
  }

  // Gyroscope: spins (and static rows, where the core uses them) on top of what the
  // accelerometer's statics already say, so the two are designed together: the gyroscope for
  // each of the shortest accelerometer designs (more or longer statics can spare spins), the
  // shortest sum wins.
  std::vector<Candidate> static_options;
  std::vector<const Candidate*> options;
  if (r.gyroscope) {
    for (const auto& c : spins) options.push_back(&c);
    for (double dwell : {5.0, 10.0, 20.0, 40.0})
      for (const auto& c : statics) {
        Candidate sc = c;
        sc.gyro *= std::sqrt(static_gyro_weight(s, r.noise.gyro_radps_per_rthz / std::sqrt(dwell),
                                                cache.squared_statics));
        sc.acquire_s = dwell;
        static_options.push_back(sc);
      }
    for (const auto& c : static_options) options.push_back(&c);
  }
  constexpr size_t kJointCandidates = 6;
  double best_total = std::numeric_limits<double>::infinity();
  std::vector<Candidate> acc_steps, gyro_steps;
  for (size_t i = 0; i < std::min(kJointCandidates, acc_designs.size()); ++i) {
    const StaticDesign& d = acc_designs[i];
    if (!r.gyroscope) {
      acc_steps = d.steps;
      break;
    }
    Info base = Info::Zero();
    for (const auto& c : d.steps) {
      const double w = static_gyro_weight(s, r.noise.gyro_radps_per_rthz / std::sqrt(c.acquire_s),
                                          cache.squared_statics);
      base += w * c.acquire_s * c.gyro * c.gyro.transpose();
    }
    const auto picks = design_gyro(base, options);
    if (!picks) continue;
    double total = d.stand_s;
    std::vector<Candidate> statics_here = d.steps, spins_here;
    for (const Candidate* p : *picks) {
      total += cost_s(*p);
      (p->kind == StepKind::rate_step ? spins_here : statics_here).push_back(*p);
    }
    if (total >= best_total) continue;
    best_total = total;
    if (statics_here.size() > d.steps.size())
      statics_here = order_statics(s, std::move(statics_here), zero);
    acc_steps = std::move(statics_here);
    gyro_steps = std::move(spins_here);
  }
  if (r.gyroscope && !std::isfinite(best_total))
    return DesignFailure{unobservable_reason("gyroscope", spins.empty() ? statics : spins, false)};
  gyro_steps =
      order_spins(s, std::move(gyro_steps), acc_steps.empty() ? zero : acc_steps.back().angles_deg);

  Plan plan;
  plan.name = r.name;
  plan.description = r.description;
  plan.settle_s = r.settle_s;
  plan.calibrate_accelerometer = r.accelerometer;
  plan.calibrate_gyroscope = r.gyroscope;
  plan.limits = r.limits;
  // The plan's dwell_s is the most common dwell; steps with another carry their own.
  std::map<double, int> count;
  for (const auto& c : acc_steps) ++count[c.acquire_s];
  plan.dwell_s =
      count.empty() ? 10.0 : std::max_element(count.begin(), count.end(), [](auto& a, auto& b) {
                               return a.second < b.second;
                             })->first;
  for (const auto& c : acc_steps)
    plan.steps.push_back(
        to_step(s, c, c.acquire_s == plan.dwell_s ? std::nullopt : std::optional(c.acquire_s)));
  for (const auto& c : gyro_steps) plan.steps.push_back(to_step(s, c, std::nullopt));
  return plan;
}

TravelPlan travel_of(const Stand& s, const Plan& plan) {
  TravelRequest request{plan.source_name,
                        s.axes,
                        travel_steps(plan, s.config.table),
                        std::vector<double>(s.axes.size(), 0.0),
                        0,
                        {}};
  return plan_travel(request);
}

Vector9d sigma_of(const TriadCheck& c) {
  Vector9d v = c.sigma;
  for (int k = 0; k < 9; ++k)
    if (!c.report.estimable[k]) v(k) = std::numeric_limits<double>::infinity();
  return v;
}

Vector9d units(const Stand& s, bool accelerometer) {
  Vector9d u = Vector9d::Ones();
  u.head<3>().setConstant(
      accelerometer ? s.g
                    : (s.fastest_radps > 0 ? s.fastest_radps : calibration::kEarthRate_radps));
  return u;
}

// What plan-check says against the last design when the search gives up.
std::string check_problem(const PlanCheck& c, const DesignRequest& r, double acc_over,
                          double gyro_over) {
  for (const auto& [wanted, t, name] :
       {std::tuple{r.accelerometer, &c.accelerometer, "accelerometer"},
        std::tuple{r.gyroscope, &c.gyroscope, "gyroscope"}}) {
    if (!wanted || t->fully_observable()) continue;
    std::string combos;
    for (const auto& u : t->report.unobservable) combos += (combos.empty() ? "" : ", ") + u;
    return std::string("plan-check finds the ") + name + " at rank " +
           std::to_string(t->report.rank) + " of 9 with the steps this stand can make (" + combos +
           " not observable)";
  }
  return "plan-check finds a sigma " + std::to_string(std::max(acc_over, gyro_over)) +
         " times its target after the search's rounds";
}

// Design for the targets, tightening them where check_plan finds a sigma above its target.
std::variant<DesignResult, DesignFailure> design_for(const Stand& s, const DesignRequest& r,
                                                     const Vector9d& acc_t, const Vector9d& gyro_t,
                                                     SearchState& cache) {
  Vector9d acc_inner = acc_t, gyro_inner = gyro_t;
  cache.squared_statics = true;
  std::string last_problem = "no design converged";
  for (int round = 0; round < 8; ++round) {
    DesignResult out;
    auto attempt = design_once(s, r, acc_inner, gyro_inner, cache, &out.candidates);
    if (auto* f = std::get_if<DesignFailure>(&attempt)) return *f;
    out.plan = std::move(std::get<Plan>(attempt));
    out.plan.source_name = r.name + ".toml";
    out.check = check_plan(out.plan, s.chain, s.config.site, r.noise);
    out.travel = travel_of(s, out.plan);
    if (!out.travel.ok()) return DesignFailure{out.travel.refusal->error.what()};
    const double acc_over =
        r.accelerometer ? sigma_of(out.check.accelerometer).cwiseQuotient(acc_t).maxCoeff() : 0.0;
    const double gyro_over =
        r.gyroscope ? sigma_of(out.check.gyroscope).cwiseQuotient(gyro_t).maxCoeff() : 0.0;
    if (r.gyroscope && cache.squared_statics && out.check.gyroscope.squared_rows_left_out > 0) {
      cache.squared_statics = false;  // the search counted rows the core will not use
      continue;
    }
    if (acc_over <= kTargetSlack && gyro_over <= kTargetSlack && out.check.ok()) {
      out.duration_s = plan_duration_s(out.plan);
      out.worst_normalised = worst_normalised_sigma(out.check, s.config);
      return out;
    }
    last_problem = check_problem(out.check, r, acc_over, gyro_over);
    if (!std::isfinite(acc_over) || !std::isfinite(gyro_over)) break;
    if (acc_over > kTargetSlack) acc_inner /= acc_over * 1.003;
    if (gyro_over > kTargetSlack) gyro_inner /= gyro_over * 1.003;
  }
  return DesignFailure{last_problem};
}

Stand make_stand(const config::StandConfig& config) {
  Stand s{config, config::make_stand_chain(config), travel_axes(config.table), 0.0, {}, false, 0.0};
  s.g = calibration::site_gravity_mps2(config.site);
  s.earth_enu = calibration::earth_rate_enu_radps(config.site.latitude_deg);
  for (size_t k = 0; k < s.axes.size(); ++k)
    if (axis_can_spin(config, k)) {
      s.can_spin = true;
      s.fastest_radps = std::max(s.fastest_radps, s.axes[k].max_rate_dps * calibration::kDegToRad);
    }
  return s;
}

}  // namespace

double worst_normalised_sigma(const PlanCheck& check, const config::StandConfig& stand) {
  const Stand s = make_stand(stand);
  double worst = 0.0;
  if (check.calibrate_accelerometer)
    worst = std::max(worst, sigma_of(check.accelerometer).cwiseQuotient(units(s, true)).maxCoeff());
  if (check.calibrate_gyroscope)
    worst = std::max(worst, sigma_of(check.gyroscope).cwiseQuotient(units(s, false)).maxCoeff());
  return worst;
}

std::variant<DesignResult, DesignFailure> design_plan(const config::StandConfig& stand,
                                                      const DesignRequest& request) {
  if (!request.accelerometer && !request.gyroscope)
    return DesignFailure{"nothing to design for: calibrate neither triad"};
  const Stand s = make_stand(stand);
  const bool targeted = (!request.accelerometer || request.acc_targets) &&
                        (!request.gyroscope || request.gyro_targets);
  if (targeted) {
    SearchState cache;
    auto out = design_for(s, request, request.acc_targets.value_or(Vector9d::Ones()),
                          request.gyro_targets.value_or(Vector9d::Ones()), cache);
    if (auto* d = std::get_if<DesignResult>(&out);
        d && request.budget_s && d->travel.duration_s > *request.budget_s)
      return DesignFailure{"the shortest plan that meets the targets takes " +
                           std::to_string(static_cast<long>(std::ceil(d->travel.duration_s))) +
                           " s with moves, more than the budget"};
    return out;
  }
  if (!request.budget_s) return DesignFailure{"give targets or a time budget"};
  // Budget: bisect τ (log scale) for the smallest whose plan fits.
  const Vector9d acc_u = units(s, true), gyro_u = units(s, false);
  SearchState cache;
  auto at = [&](double tau) { return design_for(s, request, acc_u * tau, gyro_u * tau, cache); };
  // τ = 1 % is the loosest worth designing for (a scale error known to 1 % calibrates nothing),
  // and far looser targets let a design pass with a parameter barely seen, which plan-check's
  // rank (relative singular values above 1e-4) would refuse.
  double hi = kLoosestBudgetTarget;
  auto best = at(hi);
  if (auto* f = std::get_if<DesignFailure>(&best)) return *f;
  if (std::get<DesignResult>(best).travel.duration_s > *request.budget_s)
    return DesignFailure{"no plan of this stand fits in the budget: the shortest found takes " +
                         std::to_string(static_cast<long>(
                             std::ceil(std::get<DesignResult>(best).travel.duration_s))) +
                         " s with moves"};
  double lo = 1e-9;
  for (int it = 0; it < 30 && hi / lo > 1.01; ++it) {
    const double mid = std::sqrt(lo * hi);
    auto trial = at(mid);
    const auto* d = std::get_if<DesignResult>(&trial);
    if (d && d->travel.duration_s <= *request.budget_s) {
      hi = mid;
      best = std::move(trial);
    } else {
      lo = mid;
    }
  }
  return best;
}

}  // namespace calstand::plans
