#include "tools/standcal/history/history_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "tools/standcal/svg_plot.hpp"

namespace calstand::standcal {

namespace {

constexpr const char* kTriads[] = {"accelerometer", "gyroscope"};
constexpr const char* kGroups[] = {"bias", "scale_error", "nonorthogonality"};

// The components of a group in result.json's layout: [x, y, z] or {"xy", "xz", "yz"}.
std::vector<std::string> components(const std::string& group) {
  if (group == "nonorthogonality") return {"xy", "xz", "yz"};
  return {"x", "y", "z"};
}

nlohmann::json component(const nlohmann::json& values, const std::string& group, size_t i) {
  if (values.is_array()) return i < values.size() ? values[i] : nlohmann::json();
  if (values.is_object()) return values.value(components(group)[i], nlohmann::json());
  return nullptr;
}

bool solved(const nlohmann::json& triad) { return triad.is_object() && triad.contains("bias"); }

nlohmann::json triad_of(const nlohmann::json& result, const char* name) {
  if (!result.is_object() || !result.contains(name)) return nullptr;
  const nlohmann::json& t = result[name];
  if (!solved(t)) return t;
  nlohmann::json out;
  for (const char* g : kGroups) out[g] = t.value(g, nlohmann::json());
  out["sigma"] = t.value("sigma", nlohmann::json());
  return out;
}

std::string unit_of(const std::string& triad, const std::string& group) {
  if (group != "bias") return "";
  return triad == "accelerometer" ? " m/s²" : " rad/s";
}

std::string number(const nlohmann::json& v) {
  if (!v.is_number()) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
  return buf;
}

}  // namespace

double days_since_epoch(const std::string& s) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, se = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d", &y, &mo, &d, &h, &mi, &se) != 6)
    return std::numeric_limits<double>::quiet_NaN();
  // Days from civil (Howard Hinnant's algorithm): no time zone of the machine involved.
  y -= mo <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days = era * 146097.0 + doe - 719468.0;
  return days + (h * 3600.0 + mi * 60.0 + se) / 86400.0;
}

nlohmann::json history_json(const std::vector<lab::HistoryEntry>& sessions) {
  nlohmann::json list = nlohmann::json::array();
  auto or_null = [](const std::string& v) {
    return v.empty() ? nlohmann::json() : nlohmann::json(v);
  };
  for (const lab::HistoryEntry& e : sessions)
    list.push_back({{"id", e.id},
                    {"station", e.station},
                    {"dut", e.dut},
                    {"plan", e.plan},
                    {"outcome", or_null(e.outcome)},
                    {"started", or_null(e.started)},
                    {"ended", or_null(e.ended)},
                    {"accelerometer", triad_of(e.result, "accelerometer")},
                    {"gyroscope", triad_of(e.result, "gyroscope")}});
  return {{"sessions", list}};
}

std::string history_text(const std::vector<lab::HistoryEntry>& sessions) {
  std::ostringstream out;
  out << sessions.size() << (sessions.size() == 1 ? " session" : " sessions")
      << " (estimate ± 1σ)\n";
  for (const lab::HistoryEntry& e : sessions) {
    out << "\n"
        << (e.started.empty() ? "(not started)" : e.started) << "  " << e.id << "  station "
        << e.station << "  dut " << (e.dut.empty() ? "—" : e.dut) << "  plan " << e.plan << "  "
        << (e.outcome.empty() ? "—" : e.outcome) << "\n";
    for (const char* name : kTriads) {
      const nlohmann::json t =
          e.result.is_object() ? e.result.value(name, nlohmann::json()) : nlohmann::json();
      if (!solved(t)) {
        out << "  " << name << ": "
            << (t.is_object() ? "not identifiable (" + t.value("reason", std::string("?")) + ")"
                              : std::string("no result"))
            << "\n";
        continue;
      }
      const nlohmann::json sigma = t.value("sigma", nlohmann::json::object());
      for (const char* g : kGroups) {
        char head[48];
        std::snprintf(head, sizeof head, "  %-13s %-16s", name, g);
        out << head;
        const auto names = components(g);
        for (size_t i = 0; i < names.size(); ++i)
          out << "  " << names[i] << " " << number(component(t.value(g, nlohmann::json()), g, i))
              << " ± " << number(component(sigma.value(g, nlohmann::json()), g, i));
        out << unit_of(name, g) << "\n";
      }
    }
  }
  return out.str();
}

std::string history_svg(const std::vector<lab::HistoryEntry>& sessions, const std::string& title) {
  double t0 = std::numeric_limits<double>::quiet_NaN();
  for (const auto& e : sessions) {
    const double d = days_since_epoch(e.started);
    if (std::isfinite(d) && !(d >= t0)) t0 = d;
  }
  svg::Figure fig;
  fig.title = title;
  fig.columns = 3;
  fig.panel_width = 460.0;
  fig.plot_height = 220.0;
  for (const char* name : kTriads) {
    for (const char* g : kGroups) {
      svg::Panel p;
      p.title = std::string(name) + " " + g;
      p.x_label = "days since the first session";
      p.y_label = std::string(g) + unit_of(name, g);
      p.log_y = false;
      const auto names = components(g);
      for (size_t i = 0; i < names.size(); ++i) {
        const char* colour = svg::kPalette[i];
        svg::Series s(names[i], svg::Style(colour, "", 1.5, true, svg::Marker::circle));
        svg::Band b(names[i] + " ±1σ", colour);
        for (const auto& e : sessions) {
          const nlohmann::json t =
              e.result.is_object() ? e.result.value(name, nlohmann::json()) : nlohmann::json();
          const double day = days_since_epoch(e.started) - t0;
          if (!solved(t) || !std::isfinite(day)) continue;
          const nlohmann::json v = component(t.value(g, nlohmann::json()), g, i);
          const nlohmann::json sd = component(
              t.value("sigma", nlohmann::json::object()).value(g, nlohmann::json()), g, i);
          if (!v.is_number()) continue;
          s.x.push_back(day);
          s.y.push_back(v.get<double>());
          if (sd.is_number()) {
            b.x.push_back(day);
            b.lo.push_back(v.get<double>() - sd.get<double>());
            b.hi.push_back(v.get<double>() + sd.get<double>());
          }
        }
        p.series.push_back(std::move(s));
        if (!b.x.empty()) p.bands.push_back(std::move(b));
      }
      fig.panels.push_back(std::move(p));
    }
  }
  return svg::render(fig);
}

}  // namespace calstand::standcal
