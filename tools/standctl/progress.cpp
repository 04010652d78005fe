#include "tools/standctl/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

Progress progress_from_json(const nlohmann::json& s) {
  Progress p;
  if (!s.is_object()) return p;
  auto get_str = [&](const char* k) {
    const auto it = s.find(k);
    return it != s.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  auto get_num = [&](const char* k, double fallback) {
    const auto it = s.find(k);
    return it != s.end() && it->is_number() ? it->get<double>() : fallback;
  };
  p.state = get_str("state");
  p.step = static_cast<long>(get_num("step", 0));
  p.steps = static_cast<long>(get_num("steps", 0));
  p.eta_s = get_num("eta_s", -1);
  p.prompt = get_str("prompt");
  p.error = get_str("error");
  return p;
}

namespace {
std::string eta_text(const Progress& p) {
  if (p.eta_s < 0) return "";
  return "ETA " + format_duration(p.eta_s);
}
}  // namespace

std::string progress_bar(const Progress& p, int width) {
  const double frac =
      p.steps > 0 ? std::clamp(static_cast<double>(p.step) / static_cast<double>(p.steps), 0.0, 1.0)
                  : 0.0;
  const int filled = static_cast<int>(std::lround(frac * width));
  std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(width - filled), '-') + "]";
  std::string line =
      bar + "  " + std::to_string(p.step) + "/" + std::to_string(p.steps) + "  " + p.state;
  if (const auto eta = eta_text(p); !eta.empty() && p.state != "done") line += "  " + eta;
  return line;
}

std::string progress_line(const std::string& id, const Progress& p) {
  std::string line = "session " + id + ": step " + std::to_string(p.step) + "/" +
                     std::to_string(p.steps) + " " + p.state;
  if (const auto eta = eta_text(p); !eta.empty() && p.state != "done") line += ", " + eta;
  if (!p.error.empty()) line += " (" + p.error + ")";
  return line;
}

namespace {

// Two significant digits; from 10 on without an exponent (ppm and µrad are often 10…10⁵:
// "120 ppm", not "1.2e+02 ppm").
std::string sci(double v) {
  char buf[32];
  if (std::abs(v) >= 10.0 && std::abs(v) < 1e6) {
    const double step = std::pow(10.0, std::floor(std::log10(std::abs(v))) - 1.0);
    std::snprintf(buf, sizeof buf, "%.0f", std::round(v / step) * step);
  } else {
    std::snprintf(buf, sizeof buf, "%.2g", v);
  }
  return buf;
}

// The display unit of a parameter group: the file's SI for biases, ppm and µrad (× 1e6) for
// the dimensionless scale errors and pairs, as `standctl result` shows them.
struct LiveUnit {
  const char* name;
  double per_si;
};

LiveUnit live_unit(const std::string& triad, const std::string& group) {
  if (group == "bias") return {triad == "gyroscope" ? "rad/s" : "m/s²", 1.0};
  if (group == "scale_error") return {"ppm", 1e6};
  return {"µrad", 1e6};
}

// Parameter name, estimate and sigma of a triad block in kParameterNames order.
struct LiveParam {
  std::string name, group;
  double value, sigma;
};

std::vector<LiveParam> live_params(const nlohmann::json& live, const char* triad) {
  std::vector<LiveParam> out;
  if (!live.is_object() || !live.contains(triad)) return out;
  const auto& a = live[triad];
  if (!a.is_object() || !a.contains("sigma")) return out;
  const auto& s = a["sigma"];
  auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : 0.0; };
  const char* axes[3] = {"x", "y", "z"};
  for (const char* g : {"bias", "scale_error"})
    for (int i = 0; i < 3; ++i)
      if (a.contains(g) && a[g].is_array() && a[g].size() == 3 && s.contains(g))
        out.push_back({std::string(g) + "." + axes[i], g, num(a[g][i]), num(s[g][i])});
  for (const char* pair : {"xy", "xz", "yz"})
    if (a.contains("nonorthogonality") && s.contains("nonorthogonality"))
      out.push_back({std::string("nonorthogonality.") + pair, "nonorthogonality",
                     num(a["nonorthogonality"].value(pair, nlohmann::json())),
                     num(s["nonorthogonality"].value(pair, nlohmann::json()))});
  return out;
}

// "σ bias ≤ 3.1e-04 m/s², scale_error ≤ 40 ppm, nonorthogonality ≤ 62 µrad"
std::string worst_sigmas(const std::vector<LiveParam>& params, const char* triad) {
  double worst[3] = {0, 0, 0};
  for (const auto& p : params) {
    const int g = p.group == "bias" ? 0 : p.group == "scale_error" ? 1 : 2;
    worst[g] = std::max(worst[g], p.sigma);
  }
  std::string out = "σ";
  const char* groups[3] = {"bias", "scale_error", "nonorthogonality"};
  for (int g = 0; g < 3; ++g) {
    const LiveUnit u = live_unit(triad, groups[g]);
    out +=
        std::string(g ? ", " : " ") + groups[g] + " ≤ " + sci(worst[g] * u.per_si) + " " + u.name;
  }
  return out;
}

// "worst σ PARAM S / target T (×R)[, targets met]" from a live estimate's worst/targets_met
// pair (the accelerometer's keys, or the gyroscope's with the gyroscope_ prefix).
std::string worst_text(const nlohmann::json& worst, bool met) {
  std::string line = "worst σ " + worst.value("parameter", "?") + " " +
                     sci(worst.value("sigma", 0.0)) + " / target " +
                     sci(worst.value("target", 0.0)) + " (×" + sci(worst.value("ratio", 0.0)) + ")";
  if (met) line += ", targets met";
  return line;
}

std::string accelerometer_summary(const nlohmann::json& live) {
  const auto params = live_params(live, "accelerometer");
  if (params.empty()) return "";
  const std::string head = "live: " + std::to_string(live.value("steps", 0)) + " steps";
  if (live.contains("worst") && live["worst"].is_object())
    return head + ", " + worst_text(live["worst"], live.value("targets_met", false));
  return head + ", " + worst_sigmas(params, "accelerometer");
}

std::string gyroscope_summary(const nlohmann::json& live) {
  const auto params = live_params(live, "gyroscope");
  if (params.empty()) return "";
  const std::string head =
      "live gyroscope: " + std::to_string(live.value("gyroscope_steps", 0)) + " rate steps, ";
  if (live.contains("gyroscope_worst") && live["gyroscope_worst"].is_object())
    return head + worst_text(live["gyroscope_worst"], live.value("gyroscope_targets_met", false));
  return head + worst_sigmas(params, "gyroscope");
}

std::string with_unit(double si, const LiveUnit& u) {
  return format_number(si * u.per_si) + " " + u.name;
}

}  // namespace

std::string live_summary(const nlohmann::json& live) {
  const std::string acc = accelerometer_summary(live);
  const std::string gyro = gyroscope_summary(live);
  return acc.empty() ? gyro : gyro.empty() ? acc : acc + "\n" + gyro;
}

std::vector<std::vector<std::string>> live_rows(const nlohmann::json& live) {
  std::vector<std::vector<std::string>> rows;
  for (const char* triad : {"accelerometer", "gyroscope"}) {
    // The accelerometer's [stop_early] targets are under "targets" (their name from before the
    // gyroscope had any), the gyroscope's under "gyroscope_targets".
    const char* key = std::string(triad) == "accelerometer" ? "targets" : "gyroscope_targets";
    const nlohmann::json targets =
        live.is_object() ? live.value(key, nlohmann::json::object()) : nlohmann::json::object();
    for (const auto& p : live_params(live, triad)) {
      const LiveUnit u = live_unit(triad, p.group);
      const bool has_target = targets.contains(p.group) && targets[p.group].is_number();
      const std::string target = has_target
                                     ? with_unit(targets[p.group].get<double>(), u) +
                                           (p.sigma < targets[p.group].get<double>() ? " ok" : "")
                                     : "";
      rows.push_back({std::string(triad) + "." + p.name, with_unit(p.value, u),
                      with_unit(p.sigma, u), target});
    }
  }
  return rows;
}

std::string LiveLinePrinter::changed(const nlohmann::json& live) {
  std::string out;
  const std::string lines[2] = {accelerometer_summary(live), gyroscope_summary(live)};
  for (int i = 0; i < 2; ++i) {
    if (lines[i].empty() || lines[i] == last_[i]) continue;
    last_[i] = lines[i];
    out += (out.empty() ? "" : "\n") + lines[i];
  }
  return out;
}

}  // namespace calstand::standctl
