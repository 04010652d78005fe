#include "tools/standctl/plan_text.hpp"

#include <cstdio>

#include "tools/standctl/command_context.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

std::string joined(const json& names, const char* sep) {
  std::string out;
  if (!names.is_array()) return out;
  for (const auto& n : names)
    out += (out.empty() ? "" : sep) + (n.is_string() ? n.get<std::string>() : n.dump());
  return out;
}

// "gyroscope rank 7: a - b, c" for each triad the plan calibrates that stays below rank 9.
std::string unobservable_text(const json& plan) {
  std::string out;
  const json obs = plan.value("observability", json::object());
  for (const auto& triad : plan.value("triads", json::array())) {
    if (!triad.is_string()) continue;
    const json t = obs.value(triad.get<std::string>(), json::object());
    if (t.value("rank", 0) >= 9) continue;
    out += (out.empty() ? "" : "; ") + triad.get<std::string>() + " rank " + cell(t, "rank") +
           ": " + joined(t.value("unobservable", json::array()), ", ");
  }
  return out.empty() ? "-" : out;
}

std::string angles_text(const json& by_axis) {
  std::string out;
  if (!by_axis.is_object()) return "-";
  for (const auto& [axis, v] : by_axis.items()) {
    char buf[64];
    if (v.is_number())
      std::snprintf(buf, sizeof buf, "%.3f°", v.get<double>());
    else
      std::snprintf(buf, sizeof buf, "stays");
    out += (out.empty() ? "" : " ") + axis + " " + buf;
  }
  return out.empty() ? "-" : out;
}

std::string spin_text(const json& pos) {
  if (pos.value("kind", "") != "rate") return pos.contains("prompt") ? cell(pos, "prompt") : "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s at %g °/s, %g rev", pos.value("rate_axis", "?").c_str(),
                pos.value("rate_dps", 0.0), pos.value("revolutions", 0.0));
  return buf;
}

}  // namespace

std::string plans_text(const json& listing) {
  const json plans = listing.value("plans", json::array());
  if (plans.empty()) return "no plans in the daemon's plans_dirs\n";
  TextTable t({"NAME", "STEPS", "DURATION", "TRIADS", "UNOBSERVABLE"});
  for (const auto& p : plans) {
    if (p.contains("error")) {
      t.add({cell(p, "name"), "-", "-", "-", "error: " + cell(p, "error")});
      continue;
    }
    const double duration_s = p.value("duration_s", 0.0);
    t.add({cell(p, "name"), cell(p, "steps"), format_duration(duration_s),
           joined(p.value("triads", json::array()), ","), unobservable_text(p)});
  }
  return t.str();
}

std::string plan_text(const json& plan) {
  std::string out = "plan " + cell(plan, "name") + ": " + cell(plan, "description") + "\n";
  out += "  source " + cell(plan, "source") + ", " + cell(plan, "steps") + " steps, " +
         format_duration(plan.value("duration_s", 0.0)) +
         " of settling and acquisition, calibrates " +
         joined(plan.value("triads", json::array()), ", ") + "\n";
  const json obs = plan.value("observability", json::object());
  for (const auto& [triad, t] : obs.items()) {
    if (!t.is_object()) continue;
    out += "  " + triad + ": rank " + cell(t, "rank") + " of 9\n";
    for (const auto& u : t.value("unobservable", json::array()))
      out += "    unobservable: " + (u.is_string() ? u.get<std::string>() : u.dump()) + "\n";
  }
  TextTable steps({"STEP", "KIND", "PLAN ANGLES", "PLANNED TARGET", "SPIN / PROMPT", "TIME"});
  for (const auto& pos : plan.value("positions", json::array()))
    steps.add({cell(pos, "step"), cell(pos, "kind"), angles_text(pos.value("angles_deg", json())),
               angles_text(pos.value("target_deg", json())), spin_text(pos),
               format_duration(pos.value("duration_s", 0.0))});
  if (!steps.empty()) out += steps.str();
  return out;
}

}  // namespace calstand::standctl
