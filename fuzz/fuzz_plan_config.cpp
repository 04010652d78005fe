// libFuzzer: arbitrary text into the two TOML readers of calstand — standd.toml
// (config::parse_stand_config) and plans (plans::parse_plan, then validate_plan_against_stand
// on the reference stand of config/standd.example.toml). The first byte picks the reader.
// toml++ is compiled into the target (header-only mode) so that its parser is instrumented too.
// Invariants (abort on violation):
//   - bad input ends in a LocatedError whose line lies within the text; nothing else is thrown;
//   - a config that loads has, for every axis, finite limits min < max that its target and
//     encoder registers can encode (config/axis_encoding.hpp);
//   - a plan that passes validation keeps every bound of planning/plan_limits.hpp, re-checked
//     here independently: ≤ 10,000 steps, settle and dwell finite in 0..3600 s, angles finite
//     and within the axis limits, rates within 0.1..max_rate_dps, a rate step's turns ≤ 3600 s.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "common/located_error.hpp"
#include "config/load_config.hpp"
#include "config/read_text_file.hpp"
#include "planning/plan.hpp"
#include "planning/validate_plan.hpp"
#include "protocol/register_codec.hpp"

using namespace calstand;

namespace {

std::optional<config::StandConfig> g_stand;

int line_count(const std::string& text) {
  return 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

void check_config(const config::StandConfig& c) {
  for (const auto& a : c.table.axes) {
    if (!(std::isfinite(a.min_deg) && std::isfinite(a.max_deg) && a.min_deg < a.max_deg))
      std::abort();
    for (double v : {a.min_deg, a.max_deg}) {
      if (!protocol::encode_register_value(v, a.target).ok()) std::abort();
      if (!protocol::encode_register_value(v, a.encoder).ok()) std::abort();
    }
  }
}

const config::TableAxis& axis(const std::string& name) {
  for (const auto& a : g_stand->table.axes)
    if (a.name == name) return a;
  std::abort();
}

bool seconds_ok(double s, double max) { return std::isfinite(s) && s >= 0.0 && s <= max; }

void check_plan(const plans::Plan& p) {
  if (p.steps.empty() || p.steps.size() > 10000) std::abort();
  for (const auto& s : p.steps) {
    if (!seconds_ok(p.settle_for(s), 3600.0) || !seconds_ok(p.dwell_for(s), 3600.0)) std::abort();
    for (const auto& [name, angle] : s.angles_deg) {
      const auto& a = axis(name);
      if (!std::isfinite(angle) || angle < a.min_deg || angle > a.max_deg) std::abort();
    }
    if (s.kind == plans::StepKind::rate_step) {
      const double r = std::abs(s.rate_dps);
      if (!(r >= 0.1 && r <= axis(s.rate_axis).max_rate_dps)) std::abort();
      if (!(s.revolutions * 360.0 / r <= 3600.0)) std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_stand = config::load_stand_config(CALSTAND_SOURCE_DIR "/config/standd.example.toml");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool plan = (data[0] & 1) == 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (plan) {
      const plans::Plan p = plans::parse_plan(text, "fuzz.toml");
      if (plans::validate_plan_against_stand(p, *g_stand).empty()) check_plan(p);
    } else {
      check_config(config::parse_stand_config(text, "fuzz.toml"));
    }
  } catch (const LocatedError& e) {
    if (e.line() < 0 || e.line() > line_count(text)) std::abort();
  }
  return 0;
}
