#include "tools/standctl/result_text.hpp"

#include "tools/standctl/command_context.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

struct Unit {
  const char* name;
  double per_si;  // display value = SI value · per_si
};

Unit unit_of(const std::string& triad, const std::string& group) {
  if (group == "bias") return {triad == "gyroscope" ? "rad/s" : "m/s²", 1.0};
  if (group == "scale_error") return {"ppm", 1e6};
  return {"µrad", 1e6};
}

std::string scaled(const json& v, double per_si) {
  return v.is_number() ? format_number(v.get<double>() * per_si) : std::string("-");
}

// Rows PARAMETER VALUE SIGMA UNIT LIMIT JUDGED of a calibrated triad.
void triad_rows(TextTable& t, const std::string& triad, const json& tri, const json& judged) {
  auto judged_for = [&](const std::string& name) -> const json* {
    for (const auto& p : judged)
      if (p.value("triad", "") == triad && p.value("parameter", "") == name) return &p;
    return nullptr;
  };
  auto add = [&](const std::string& group, const std::string& name, const json& value,
                 const json& sigma) {
    const Unit u = unit_of(triad, group);
    const json* j = judged_for(name);
    t.add({triad + "." + name, scaled(value, u.per_si), scaled(sigma, u.per_si), u.name,
           j ? scaled(j->value("limit", json()), u.per_si) : "",
           j ? (j->value("pass", false) ? "pass" : "FAIL") : ""});
  };
  const json sig = tri.value("sigma", json::object());
  const char* axes[] = {"x", "y", "z"};
  for (const char* group : {"bias", "scale_error"}) {
    const json v = tri.value(group, json::array());
    const json s = sig.value(group, json::array());
    for (std::size_t i = 0; i < 3; ++i)
      add(group, std::string(group) + "." + axes[i], i < v.size() ? v[i] : json(),
          i < s.size() ? s[i] : json());
  }
  const json n = tri.value("nonorthogonality", json::object());
  const json ns = sig.value("nonorthogonality", json::object());
  for (const char* pair : {"xy", "xz", "yz"})
    add("nonorthogonality", std::string("nonorthogonality.") + pair, n.value(pair, json()),
        ns.value(pair, json()));
}

bool any_number(const json& v) {
  if (v.is_number()) return true;
  if (v.is_array() || v.is_object())
    for (const auto& e : v)
      if (any_number(e)) return true;
  return false;
}

// "accelerometer: rank 8 of 9, condition 12.5, residual rms 0.002 m/s²" and one line per
// unobservable combination.
std::string fit_lines(const std::string& triad, const json& tri) {
  if (!tri.contains("rank")) return "";
  std::string out = triad + ": rank " + cell(tri, "rank") + ", condition " +
                    cell(tri, "condition_number") + ", residual rms " + cell(tri, "residual_rms") +
                    " " + unit_of(triad, "bias").name + "\n";
  const json u = tri.value("unobservable", json::array());
  if (u.is_array())
    for (const auto& combination : u)
      out += "  unobservable: " +
             (combination.is_string() ? combination.get<std::string>() : combination.dump()) + "\n";
  return out;
}

}  // namespace

std::string absent_triad_line(const std::string& triad, const json& block) {
  if (!block.is_object()) return triad + ": not calibrated (not in the result)";
  if (block.contains("identifiable") && block["identifiable"] == false)
    return triad + ": not calibrated, not identifiable (" + cell(block, "reason") + ")";
  bool resolved = false;
  for (const char* group : {"bias", "scale_error", "nonorthogonality"})
    resolved = resolved || any_number(block.value(group, json()));
  if (resolved) return "";
  return triad + ": not calibrated (none of its parameters is resolved by this session's steps)";
}

std::string result_text(const std::string& id, const json& doc) {
  const json record = doc.value("record", json::object());
  const json judged = record.value("parameters", json::array());
  std::string out =
      "session " + id + ": method " + cell(doc, "method") + ", angles " + cell(doc, "angles");
  if (record.contains("outcome")) out += ", outcome " + cell(record, "outcome");
  if (const auto reason = cell(record, "reason"); reason != "-") out += " (" + reason + ")";
  out += "\n";
  TextTable t({"PARAMETER", "VALUE", "SIGMA", "UNIT", "LIMIT", "JUDGED"});
  std::string absent, fits;
  for (const char* triad : {"accelerometer", "gyroscope"}) {
    const json tri = doc.contains(triad) ? doc[triad] : json();
    if (const std::string line = absent_triad_line(triad, tri); !line.empty()) {
      absent += line + "\n";
      continue;
    }
    triad_rows(t, triad, tri, judged);
    fits += fit_lines(triad, tri);
  }
  if (!t.empty()) out += t.str();
  return out + absent + fits;
}

}  // namespace calstand::standctl
