#include <algorithm>
#include <cmath>

#include "common/located_error.hpp"
#include "config/toml_reader.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

namespace {

using config::TomlTable;

double non_negative(TomlTable& t, std::string_view key, double fallback) {
  auto v = t.number(key);
  if (v && *v < 0) t.fail(key, "must not be negative");
  return v.value_or(fallback);
}

std::optional<TriadLimits> read_limits(TomlTable& t, std::string_view key) {
  auto l = t.table(key);
  if (!l) return std::nullopt;
  TriadLimits out;
  for (const char* k : {"bias", "scale_error", "nonorthogonality"}) {
    auto v = l->number(k);
    if (v && !(*v > 0)) l->fail(k, "must be greater than 0 (an absolute limit)");
    if (std::string_view(k) == "bias")
      out.bias = v;
    else if (std::string_view(k) == "scale_error")
      out.scale_error = v;
    else
      out.nonorthogonality = v;
  }
  l->finish();
  return out;
}

// One triad of [stop_early]: {bias, scale_error, nonorthogonality}, 1σ targets, at least one.
TriadLimits read_triad_targets(TomlTable& s, std::string_view triad) {
  auto a = s.table(triad);
  TriadLimits out;
  out.bias = a->number("bias");
  out.scale_error = a->number("scale_error");
  out.nonorthogonality = a->number("nonorthogonality");
  for (const char* k : {"bias", "scale_error", "nonorthogonality"}) {
    const auto& v = std::string_view(k) == "bias"          ? out.bias
                    : std::string_view(k) == "scale_error" ? out.scale_error
                                                           : out.nonorthogonality;
    if (v && !(*v > 0 && std::isfinite(*v)))
      a->fail(k, "must be a finite 1σ target greater than 0");
  }
  a->finish();
  if (!out.bias && !out.scale_error && !out.nonorthogonality)
    s.fail(triad, "needs at least one of bias, scale_error, nonorthogonality");
  return out;
}

// [stop_early] accelerometer = {…}, gyroscope = {…}: each only for a triad the plan calibrates
// and has steps for (the accelerometer's live filter takes static and prompt steps, the
// gyroscope's re-solve runs after rate steps).
void read_stop_early(TomlTable& root, Plan& p) {
  auto s = root.table("stop_early");
  const bool acc = s->has("accelerometer"), gyro = s->has("gyroscope");
  if (!acc && !gyro)
    s->fail("accelerometer",
            "is required, or gyroscope: the 1σ targets of a live estimate "
            "({bias, scale_error, nonorthogonality}, SI)");
  if (acc) {
    p.stop_early = read_triad_targets(*s, "accelerometer");
    if (!p.calibrate_accelerometer)
      s->fail("accelerometer",
              "the plan does not calibrate the accelerometer (calibrate = [...]): "
              "there is no estimate to stop on");
  }
  if (gyro) {
    p.stop_early_gyroscope = read_triad_targets(*s, "gyroscope");
    if (!p.calibrate_gyroscope)
      s->fail("gyroscope",
              "the plan does not calibrate the gyroscope (calibrate = [...]): "
              "there is no estimate to stop on");
    if (std::none_of(p.steps.begin(), p.steps.end(),
                     [](const PlanStep& st) { return st.kind == StepKind::rate_step; }))
      s->fail("gyroscope",
              "acts on rate steps (the live gyroscope estimate is re-solved after each), "
              "and the plan has none");
  }
  s->finish();
}

// dwell_target = {acc_mps2, gyro_radps, min_s}: at least one target, each finite and > 0, for
// a triad the plan calibrates; min_s within the plan's dwell_s (the bound it shortens).
DwellTarget read_dwell_target(TomlTable& root, const Plan& p) {
  auto t = root.table("dwell_target");
  DwellTarget d;
  d.acc_mps2 = t->number("acc_mps2");
  d.gyro_radps = t->number("gyro_radps");
  for (const char* k : {"acc_mps2", "gyro_radps"}) {
    const auto& v = std::string_view(k) == "acc_mps2" ? d.acc_mps2 : d.gyro_radps;
    if (v && !(*v > 0 && std::isfinite(*v)))
      t->fail(k, "must be a finite 1σ of a step's mean greater than 0");
  }
  if (auto m = t->number("min_s")) {
    if (!(*m > 0 && std::isfinite(*m)))
      t->fail("min_s", "must be a finite time greater than 0 (the scatter is not trusted before)");
    if (*m > p.dwell_s)
      t->fail("min_s", "is longer than the plan's dwell_s, the longest a dwell may take");
    d.min_s = *m;
  }
  t->finish();  // an unknown key (a typo of a target's name) before "needs a target"
  if (!d.acc_mps2 && !d.gyro_radps)
    root.fail("dwell_target", "needs acc_mps2 or gyro_radps (the 1σ a step's mean must reach)");
  if (d.acc_mps2 && !p.calibrate_accelerometer)
    t->fail("acc_mps2", "the plan does not calibrate the accelerometer (calibrate = [...])");
  if (d.gyro_radps && !p.calibrate_gyroscope)
    t->fail("gyro_radps", "the plan does not calibrate the gyroscope (calibrate = [...])");
  return d;
}

std::map<std::string, double> read_angle_map(TomlTable& step, std::string_view key) {
  std::map<std::string, double> out;
  auto t = step.table(key);
  if (!t) return out;
  for (const std::string& axis : t->keys()) out[axis] = *t->number(axis);
  t->finish();
  return out;
}

PlanStep read_step(TomlTable& t) {
  PlanStep s;
  s.line = t.line();
  s.angles_deg = read_angle_map(t, "angles_deg");
  const auto rates = read_angle_map(t, "rate_dps");
  auto prompt = t.string("prompt");
  if (prompt) {
    if (prompt->empty()) t.fail("prompt", "must tell the operator what to do");
    if (!rates.empty()) t.fail("rate_dps", "a prompt step cannot also be a rate step");
    s.kind = StepKind::prompt;
    s.prompt = *prompt;
    if (auto m = t.table("mount")) {
      Eigen::Vector3d ek(m->number("alpha_deg").value_or(0.0), m->number("beta_deg").value_or(0.0),
                         m->number("gamma_deg").value_or(0.0));
      m->finish();
      s.mount_ek_deg = ek;
    }
  } else if (t.has("mount")) {
    t.fail("mount", "only a prompt step can change the mount (the operator remounts the IMU)");
  }
  if (!rates.empty()) {
    if (rates.size() != 1) t.fail("rate_dps", "a rate step turns exactly one axis");
    s.kind = StepKind::rate_step;
    s.rate_axis = rates.begin()->first;
    s.rate_dps = rates.begin()->second;
    if (s.rate_dps == 0.0) t.fail("rate_dps", "must not be 0 (a static step has no rate_dps)");
    auto rev = t.integer("revolutions");
    if (!rev)
      t.fail("revolutions",
             "is required on a rate step (whole turns, so that Earth rate "
             "across the spin axis averages out)");
    if (*rev < 1 || *rev > 10000) t.fail("revolutions", "must be a whole number 1..10000");
    s.revolutions = static_cast<int>(*rev);
    if (t.has("dwell_s")) t.fail("dwell_s", "a rate step lasts its revolutions; use revolutions");
  } else {
    if (t.has("revolutions")) t.fail("revolutions", "only a rate step (rate_dps) has revolutions");
    if (s.kind == StepKind::static_step && s.angles_deg.empty())
      t.fail("angles_deg", "a static step needs the angle of every axis");
  }
  if (auto rec = t.string("record")) {
    if (*rec != "allan")
      t.fail("record", "\"" + *rec + "\" is not \"allan\" (the only kind of recording)");
    if (s.kind != StepKind::static_step)
      t.fail("record", "only a static step can be a noise recording (no rate_dps, no prompt)");
    s.allan_record = true;
  }
  if (t.has("settle_s")) s.settle_s = non_negative(t, "settle_s", 0.0);
  if (t.has("dwell_s")) {
    s.dwell_s = non_negative(t, "dwell_s", 0.0);
    if (*s.dwell_s <= 0) t.fail("dwell_s", "must be greater than 0");
  }
  t.finish();
  return s;
}

}  // namespace

Plan parse_plan(std::string_view toml_text, const std::string& source_name) {
  const toml::table doc = config::parse_toml(toml_text, source_name);
  TomlTable root(doc, "", source_name);
  Plan p;
  p.source_name = source_name;
  p.source_bytes = toml_text.size();
  p.name = root.string("name").value_or("");
  if (p.name.empty()) root.fail("name", "is required (the plan's name)");
  p.description = root.string("description").value_or("");
  p.settle_s = non_negative(root, "settle_s", p.settle_s);
  p.dwell_s = non_negative(root, "dwell_s", p.dwell_s);
  if (root.has("settle_s")) p.settle_line = root.line_of("settle_s");
  if (root.has("dwell_s")) p.dwell_line = root.line_of("dwell_s");
  if (!(p.dwell_s > 0)) root.fail("dwell_s", "must be greater than 0");
  if (auto c = root.strings("calibrate")) {
    p.calibrate_accelerometer = p.calibrate_gyroscope = false;
    for (const auto& triad : *c) {
      if (triad == "accelerometer")
        p.calibrate_accelerometer = true;
      else if (triad == "gyroscope")
        p.calibrate_gyroscope = true;
      else
        root.fail("calibrate", "\"" + triad + "\" is not \"accelerometer\" or \"gyroscope\"");
    }
    if (c->empty()) root.fail("calibrate", "must name at least one triad");
  }
  if (auto l = root.table("limits")) {
    p.limits.accelerometer = read_limits(*l, "accelerometer");
    p.limits.gyroscope = read_limits(*l, "gyroscope");
    l->finish();
  }
  for (auto& st : root.tables("step")) p.steps.push_back(read_step(st));
  if (p.steps.empty()) root.fail("step", "a plan needs at least one [[step]]");
  // After the steps: a gyroscope target needs rate steps to act on.
  if (root.has("stop_early")) read_stop_early(root, p);
  if (root.has("dwell_target")) p.dwell_target = read_dwell_target(root, p);
  if (std::all_of(p.steps.begin(), p.steps.end(), [](const PlanStep& s) { return s.allan_record; }))
    root.fail("step",
              "every step is a noise recording (record = \"allan\"): a plan also needs "
              "steps to calibrate with");
  root.finish();
  return p;
}

double step_duration_s(const Plan& plan, const PlanStep& step) {
  if (step.kind == StepKind::rate_step)
    return plan.settle_for(step) + step.revolutions * 360.0 / std::abs(step.rate_dps);
  return plan.settle_for(step) + plan.dwell_for(step);
}

}  // namespace calstand::plans
