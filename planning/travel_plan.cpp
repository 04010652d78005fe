#include "planning/travel_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace calstand::plans {

namespace {

constexpr double kTurn_deg = 360.0;
// Angles that land on a limit through k·360° arithmetic are inside it.
constexpr double kLimitSlack_deg = 1e-9;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(v) < 5e-10 ? 0.0 : v);
  return buf;
}

// One choice for one axis after one step: where it ends, what it moved to, and the least
// total motion of any choice sequence leading here.
struct Node {
  double end_deg = 0.0;
  std::optional<double> target_deg;  // the move before the step (none: the axis stays)
  double low_deg = 0.0, high_deg = 0.0;
  double cost_deg = 0.0;
  int parent = -1;  // index into the previous layer
};

struct AxisPlan {
  std::vector<Node> per_step;  // indexed like request.steps (empty nodes before first_step)
  std::optional<TravelRefusal> refusal;
};

double spin_of(const TravelRequest& r, const TravelStep& s, int axis) {
  if (s.kind != StepKind::rate_step || s.rate_axis != axis) return 0.0;
  return spin_travel_deg(s.rate_dps, s.revolutions, s.settle_s, r.axes[axis].max_accel_dps2,
                         r.options.rate_margin_s);
}

std::optional<double> given_angle(const TravelStep& s, int axis) {
  if (axis < static_cast<int>(s.angles_deg.size())) return s.angles_deg[axis];
  return std::nullopt;
}

double nearest_equivalent(double angle_deg, double near_deg) {
  return angle_deg + kTurn_deg * std::round((near_deg - angle_deg) / kTurn_deg);
}

std::string step_key(int index, bool spin, const std::string& axis) {
  return "step[" + std::to_string(index + 1) + "]." + (spin ? "rate_dps." : "angles_deg.") + axis;
}

// How far [a, b] (either order) sticks out of the axis's travel.
double overshoot_deg(const TravelAxis& ax, double a, double b) {
  return std::max(0.0, ax.min_deg - std::min(a, b)) + std::max(0.0, std::max(a, b) - ax.max_deg);
}

TravelRefusal refuse(const TravelRequest& r, int step, int axis, double from_deg,
                     double delta_deg) {
  const TravelStep& s = r.steps[step];
  const TravelAxis& ax = r.axes[axis];
  const bool spin = delta_deg != 0.0;
  const std::optional<double> given = given_angle(s, axis);
  // The equivalent that sticks out least, and the angle beyond the limit it reaches.
  const double base = given ? *given : from_deg;
  const double mid = 0.5 * (ax.min_deg + ax.max_deg) - 0.5 * delta_deg;
  double best = nearest_equivalent(base, mid);
  for (int k = -2; k <= 2; ++k) {
    const double x = nearest_equivalent(base, mid) + k * kTurn_deg;
    if (overshoot_deg(ax, x, x + delta_deg) < overshoot_deg(ax, best, best + delta_deg)) best = x;
  }
  const double lo = std::min(best, best + delta_deg), hi = std::max(best, best + delta_deg);
  const bool past_max = hi - ax.max_deg >= ax.min_deg - lo;
  const double reach = past_max ? hi : lo;
  const std::string limit = past_max ? "max_deg " + num(ax.max_deg) : "min_deg " + num(ax.min_deg);
  const std::string travel = num(ax.min_deg) + ".." + num(ax.max_deg) + "°";
  std::string what;
  if (!spin) {
    what = "axis " + ax.name + ": " + num(*given) +
           "° has no equivalent angle (k·360°) within its travel " + travel + "; the nearest, " +
           num(best) + "°, is beyond " + limit + "°";
  } else {
    const double v = std::abs(s.rate_dps);
    const double a = ax.max_accel_dps2;
    const double up = v * v / (2 * a);
    what = "axis " + ax.name + ": the spin turns " + num(std::abs(delta_deg)) + "° (spin-up " +
           num(up) + "° at max_accel_dps2 " + num(a) + ", " +
           num(s.settle_s + r.options.rate_margin_s) + " s at " + num(v) +
           "°/s for settling and margin, " + num(s.revolutions) + " revolutions, braking " +
           num(up) + "°)";
    if (std::abs(delta_deg) > ax.max_deg - ax.min_deg)
      what += ", more than the whole travel " + travel + " allows";
    else
      what += "; from the best start, " + num(best) + "°, it would reach " + num(reach) +
              "°, beyond " + limit + "° (no equivalent start, k·360°, keeps it within " + travel +
              ")";
  }
  TravelRefusal out{step, axis, reach,
                    LocatedError(r.source_name, s.line, step_key(step, spin, ax.name), what)};
  return out;
}

// A continuous axis: the equivalent nearest to where the axis is; a spin starts where it
// stands unless the plan names its start.
AxisPlan plan_continuous(const TravelRequest& r, int axis, double start_deg) {
  AxisPlan out;
  out.per_step.resize(r.steps.size());
  double at = start_deg;
  for (size_t i = static_cast<size_t>(std::max(0, r.first_step)); i < r.steps.size(); ++i) {
    const TravelStep& s = r.steps[i];
    const double delta = spin_of(r, s, axis);
    Node n;
    n.low_deg = n.high_deg = at;
    if (auto given = given_angle(s, axis)) n.target_deg = nearest_equivalent(*given, at);
    const double from = n.target_deg.value_or(at);
    n.end_deg = from + delta;
    n.low_deg = std::min({at, from, n.end_deg});
    n.high_deg = std::max({at, from, n.end_deg});
    n.cost_deg = std::abs(from - at);
    out.per_step[i] = n;
    at = n.end_deg;
  }
  return out;
}

// The next layer of choices for a limited axis after step i.
std::vector<Node> next_layer(const TravelRequest& r, int axis, const TravelStep& s,
                             const std::vector<Node>& prev, double delta) {
  const TravelAxis& ax = r.axes[axis];
  const std::optional<double> given = given_angle(s, axis);
  std::vector<Node> next;
  if (!given && delta == 0.0) {  // the step leaves the axis where it is
    for (size_t p = 0; p < prev.size(); ++p) {
      Node n = prev[p];
      n.target_deg.reset();
      n.low_deg = n.high_deg = n.end_deg;
      n.parent = static_cast<int>(p);
      next.push_back(n);
    }
    return next;
  }
  // x and x + delta within [min, max]  ⇔  x within [lo, hi]
  const double lo_deg = ax.min_deg - std::min(0.0, delta),
               hi_deg = ax.max_deg - std::max(0.0, delta);
  const double lo = lo_deg - kLimitSlack_deg, hi = hi_deg + kLimitSlack_deg;
  std::map<long long, size_t> by_angle;  // merge equal choices reached from several parents
  for (size_t p = 0; p < prev.size(); ++p) {
    const double base = given ? *given : prev[p].end_deg;
    std::vector<double> starts;
    const auto k0 = static_cast<long long>(std::ceil((lo - base) / kTurn_deg));
    const auto k1 = static_cast<long long>(std::floor((hi - base) / kTurn_deg));
    for (long long k = k0; k <= k1; ++k)
      starts.push_back(base + static_cast<double>(k) * kTurn_deg);
    // A spin whose start the plan leaves open may start anywhere that fits: where the axis
    // is (an equivalent, above) or, when that does not fit, the nearest end of the window.
    if (!given && lo_deg <= hi_deg) {
      starts.push_back(lo_deg);
      starts.push_back(hi_deg);
    }
    for (const double x : starts) {
      Node n;
      n.target_deg = x;
      n.end_deg = x + delta;
      n.low_deg = std::min({prev[p].end_deg, x, n.end_deg});
      n.high_deg = std::max({prev[p].end_deg, x, n.end_deg});
      n.cost_deg = prev[p].cost_deg + std::abs(x - prev[p].end_deg);
      n.parent = static_cast<int>(p);
      const auto key = std::llround(x * 1e6);
      auto [it, fresh] = by_angle.emplace(key, next.size());
      if (fresh) {
        next.push_back(n);
      } else if (n.cost_deg < next[it->second].cost_deg - 1e-9) {
        next[it->second] = n;
      }
    }
  }
  return next;
}

// A limited axis: a dynamic programme over the equivalent angles of every step. The choices
// of one step fall in few classes modulo 360° (the plan's angle's, and the window ends of
// spins whose start is open), each with at most travel/360 + 1 members.
AxisPlan plan_limited(const TravelRequest& r, int axis, double start_deg) {
  AxisPlan out;
  const int first = std::max(0, r.first_step);
  std::vector<std::vector<Node>> layers;
  layers.push_back({Node{start_deg, std::nullopt, start_deg, start_deg, 0.0, -1}});
  for (size_t i = static_cast<size_t>(first); i < r.steps.size(); ++i) {
    const double delta = spin_of(r, r.steps[i], axis);
    std::vector<Node> next = next_layer(r, axis, r.steps[i], layers.back(), delta);
    if (next.empty()) {
      // Every earlier choice leaves the same class modulo 360°: the nearest one is as good as any.
      out.refusal = refuse(r, static_cast<int>(i), axis, layers.back().front().end_deg, delta);
      return out;
    }
    layers.push_back(std::move(next));
  }
  // The cheapest end, ties to the one nearest the middle of the travel.
  const double mid = 0.5 * (r.axes[axis].min_deg + r.axes[axis].max_deg);
  const std::vector<Node>& last = layers.back();
  size_t best = 0;
  for (size_t k = 1; k < last.size(); ++k) {
    const double dc = last[k].cost_deg - last[best].cost_deg;
    if (dc < -1e-9 ||
        (dc <= 1e-9 && std::abs(last[k].end_deg - mid) < std::abs(last[best].end_deg - mid)))
      best = k;
  }
  out.per_step.resize(r.steps.size());
  int at = static_cast<int>(best);
  for (size_t layer = layers.size() - 1; layer >= 1; --layer) {
    const Node& n = layers[layer][static_cast<size_t>(at)];
    out.per_step[static_cast<size_t>(first) + layer - 1] = n;
    at = n.parent;
  }
  return out;
}

double step_duration(const TravelRequest& r, const TravelStep& s, double move_s) {
  double t = move_s + s.settle_s;
  if (s.kind == StepKind::rate_step && s.rate_dps != 0.0) {
    const double v = std::abs(s.rate_dps);
    const double a = r.axes[static_cast<size_t>(s.rate_axis)].max_accel_dps2;
    t += 2.0 * v / a + s.revolutions * kTurn_deg / v;  // spin-up, revolutions, braking
  } else {
    t += s.dwell_s;
  }
  return t;
}

}  // namespace

double spin_travel_deg(double rate_dps, double revolutions, double settle_s, double max_accel_dps2,
                       double rate_margin_s) {
  const double v = std::abs(rate_dps);
  if (v == 0.0) return 0.0;
  const double a = max_accel_dps2 > 0 ? max_accel_dps2 : config::kDefaultMaxAccel_dps2;
  const double turned = v * v / a + v * (settle_s + rate_margin_s) + kTurn_deg * revolutions;
  return std::copysign(turned, rate_dps);
}

double move_duration_s(double distance_deg, double max_rate_dps, double max_accel_dps2) {
  const double d = std::abs(distance_deg);
  if (d == 0.0) return 0.0;
  const double v = std::max(1.0, max_rate_dps);
  const double a = max_accel_dps2 > 0 ? max_accel_dps2 : config::kDefaultMaxAccel_dps2;
  if (d >= v * v / a) return d / v + v / a;  // accelerate, cruise, brake
  return 2.0 * std::sqrt(d / a);             // a triangle: never reaches v
}

TravelPlan plan_travel(const TravelRequest& r) {
  TravelPlan plan;
  const size_t n_axes = r.axes.size();
  std::vector<AxisPlan> per_axis;
  for (size_t j = 0; j < n_axes; ++j) {
    const double start = j < r.start_deg.size() ? r.start_deg[j] : 0.0;
    const int axis = static_cast<int>(j);
    per_axis.push_back(r.axes[j].continuous ? plan_continuous(r, axis, start)
                                            : plan_limited(r, axis, start));
    const auto& refusal = per_axis.back().refusal;
    if (refusal && (!plan.refusal || refusal->step < plan.refusal->step)) plan.refusal = refusal;
  }
  if (plan.refusal) return plan;
  plan.steps.resize(r.steps.size());
  std::vector<double> at(n_axes);
  for (size_t j = 0; j < n_axes; ++j) at[j] = j < r.start_deg.size() ? r.start_deg[j] : 0.0;
  for (size_t i = static_cast<size_t>(std::max(0, r.first_step)); i < r.steps.size(); ++i) {
    StepTravel& st = plan.steps[i];
    for (size_t j = 0; j < n_axes; ++j) {
      const Node& n = per_axis[j].per_step[i];
      st.target_deg.push_back(n.target_deg);
      st.low_deg.push_back(n.low_deg);
      st.high_deg.push_back(n.high_deg);
      st.end_deg.push_back(n.end_deg);
      const TravelAxis& ax = r.axes[j];
      if (n.target_deg)
        st.move_s = std::max(
            st.move_s, move_duration_s(*n.target_deg - at[j], ax.max_rate_dps, ax.max_accel_dps2));
      if (r.steps[i].kind == StepKind::rate_step && r.steps[i].rate_axis == static_cast<int>(j)) {
        st.spin_axis = static_cast<int>(j);
        st.spin_deg = n.end_deg - n.target_deg.value_or(at[j]);
      }
      at[j] = n.end_deg;
    }
    st.duration_s = step_duration(r, r.steps[i], st.move_s);
    plan.duration_s += st.duration_s;
  }
  return plan;
}

std::vector<TravelAxis> travel_axes(const config::TableConfig& table) {
  std::vector<TravelAxis> out;
  for (const config::TableAxis& a : table.axes)
    out.push_back({a.name, a.min_deg, a.max_deg, a.continuous, a.max_rate_dps, a.max_accel_dps2});
  return out;
}

std::vector<TravelStep> travel_steps(const Plan& plan, const config::TableConfig& table) {
  auto index_of = [&](const std::string& name, const PlanStep& s, size_t i, const char* key) {
    for (size_t k = 0; k < table.axes.size(); ++k)
      if (table.axes[k].name == name) return static_cast<int>(k);
    throw LocatedError(plan.source_name, s.line,
                       "step[" + std::to_string(i + 1) + "]." + key + "." + name,
                       "the stand has no axis \"" + name + "\"");
  };
  std::vector<TravelStep> out;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& s = plan.steps[i];
    TravelStep t;
    t.kind = s.kind;
    t.angles_deg.assign(table.axes.size(), std::nullopt);
    for (const auto& [name, angle] : s.angles_deg)
      t.angles_deg[index_of(name, s, i, "angles_deg")] = angle;
    if (s.kind == StepKind::rate_step) {
      t.rate_axis = index_of(s.rate_axis, s, i, "rate_dps");
      t.rate_dps = s.rate_dps;
      t.revolutions = s.revolutions;
    }
    t.settle_s = plan.settle_for(s);
    t.dwell_s = plan.dwell_for(s);
    t.line = s.line;
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace calstand::plans
