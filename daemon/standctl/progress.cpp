#include "daemon/standctl/progress.hpp"

#include <algorithm>

#include "daemon/standctl/text_table.hpp"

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
  const double frac = p.steps > 0 ? std::clamp(static_cast<double>(p.step) / static_cast<double>(p.steps), 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(frac * width + 0.5);
  std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(width - filled), '-') + "]";
  std::string line = bar + "  " + std::to_string(p.step) + "/" + std::to_string(p.steps) + "  " + p.state;
  if (const auto eta = eta_text(p); !eta.empty() && p.state != "done") line += "  " + eta;
  return line;
}

std::string progress_line(const std::string& id, const Progress& p) {
  std::string line = "session " + id + ": step " + std::to_string(p.step) + "/" + std::to_string(p.steps) + " " + p.state;
  if (const auto eta = eta_text(p); !eta.empty() && p.state != "done") line += ", " + eta;
  if (!p.error.empty()) line += " (" + p.error + ")";
  return line;
}

}  // namespace calstand::standctl
