#include "planning/plan_toml.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace calstand::plans {

namespace {

// Shortest round-trip form; a real stays a real ("60.0", not TOML's integer "60").
std::string real(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  std::string s(buf, end);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\')
      out += std::string("\\") + c;
    else if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04X", u);
      out += esc;
    } else
      out += c;
  }
  return out + "\"";
}

// Bare keys are A-Z a-z 0-9 _ -; any other axis name is quoted.
std::string key(const std::string& k) {
  const bool bare =
      !k.empty() && k.find_first_not_of(
                        "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos;
  return bare ? k : quoted(k);
}

std::string triad_limits(const TriadLimits& l) {
  std::string out;
  auto add = [&](const char* name, const std::optional<double>& v) {
    if (v) out += std::string(out.empty() ? "" : ", ") + name + " = " + real(*v);
  };
  add("bias", l.bias);
  add("scale_error", l.scale_error);
  add("nonorthogonality", l.nonorthogonality);
  return "{" + out + "}";
}

std::string angle_map(const std::map<std::string, double>& m) {
  std::string out;
  for (const auto& [axis, v] : m) out += (out.empty() ? "" : ", ") + key(axis) + " = " + real(v);
  return "{" + out + "}";
}

}  // namespace

std::string plan_to_toml(const Plan& plan, const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    for (std::string line; std::getline(lines, line);)
      out << (line.empty() ? "#" : "# " + line) << "\n";
    out << "\n";
  }
  out << "name = " << quoted(plan.name) << "\n";
  if (!plan.description.empty()) out << "description = " << quoted(plan.description) << "\n";
  out << "settle_s = " << real(plan.settle_s) << "\n";
  out << "dwell_s = " << real(plan.dwell_s) << "\n";
  out << "calibrate = [";
  if (plan.calibrate_accelerometer)
    out << "\"accelerometer\"" << (plan.calibrate_gyroscope ? ", " : "");
  if (plan.calibrate_gyroscope) out << "\"gyroscope\"";
  out << "]\n";
  if (plan.dwell_target) {  // a root key: before the first table
    std::string t;
    auto add = [&](const char* name, double v) {
      t += std::string(t.empty() ? "" : ", ") + name + " = " + real(v);
    };
    if (plan.dwell_target->acc_mps2) add("acc_mps2", *plan.dwell_target->acc_mps2);
    if (plan.dwell_target->gyro_radps) add("gyro_radps", *plan.dwell_target->gyro_radps);
    add("min_s", plan.dwell_target->min_s);
    out << "dwell_target = {" << t << "}\n";
  }
  if (plan.limits.accelerometer || plan.limits.gyroscope) {
    out << "\n[limits]\n";
    if (plan.limits.accelerometer)
      out << "accelerometer = " << triad_limits(*plan.limits.accelerometer) << "\n";
    if (plan.limits.gyroscope)
      out << "gyroscope = " << triad_limits(*plan.limits.gyroscope) << "\n";
  }
  if (plan.has_stop_early()) {
    out << "\n[stop_early]\n";
    if (plan.stop_early) out << "accelerometer = " << triad_limits(*plan.stop_early) << "\n";
    if (plan.stop_early_gyroscope)
      out << "gyroscope = " << triad_limits(*plan.stop_early_gyroscope) << "\n";
  }
  for (const PlanStep& s : plan.steps) {
    out << "\n[[step]]\n";
    if (s.kind == StepKind::prompt) out << "prompt = " << quoted(s.prompt) << "\n";
    if (s.mount_ek_deg)
      out << "mount = {alpha_deg = " << real(s.mount_ek_deg->x())
          << ", beta_deg = " << real(s.mount_ek_deg->y())
          << ", gamma_deg = " << real(s.mount_ek_deg->z()) << "}\n";
    if (!s.angles_deg.empty()) out << "angles_deg = " << angle_map(s.angles_deg) << "\n";
    if (s.kind == StepKind::rate_step) {
      out << "rate_dps = {" << key(s.rate_axis) << " = " << real(s.rate_dps) << "}\n";
      out << "revolutions = " << s.revolutions << "\n";
    }
    if (s.allan_record) out << "record = \"allan\"\n";
    if (s.settle_s) out << "settle_s = " << real(*s.settle_s) << "\n";
    if (s.dwell_s) out << "dwell_s = " << real(*s.dwell_s) << "\n";
  }
  return out.str();
}

}  // namespace calstand::plans
