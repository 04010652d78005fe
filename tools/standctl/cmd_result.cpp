#include "common/durable_file.hpp"
#include "common/safe_text.hpp"
#include "tools/standctl/junit.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

// A JUnit report replaces the old one whole: a CI job never reads half a report.
bool write_file(const std::string& path, const std::string& text) {
  return write_file_durably(path, text, 0666).ok();
}

// A triad of result.json as rows PARAMETER VALUE SIGMA LIMIT PASS.
void triad_rows(TextTable& t, const std::string& triad, const json& r, const json& judged) {
  const json tri = r.value(triad, json::object());
  if (tri.contains("identifiable") && tri["identifiable"] == false) {
    t.add({triad, "not identifiable", cell(tri, "reason"), "", ""});
    return;
  }
  auto judged_for = [&](const std::string& name) -> const json* {
    for (const auto& p : judged) {
      if (p.value("triad", "") == triad && p.value("parameter", "") == name) return &p;
    }
    return nullptr;
  };
  auto add = [&](const std::string& name, const json& value, const json& sigma) {
    const json* j = judged_for(name);
    const auto num = [](const json& v) {
      return v.is_number() ? format_number(v.get<double>()) : std::string("-");
    };
    t.add({triad + "." + name, num(value), num(sigma), j ? num(j->value("limit", json())) : "",
           j ? (j->value("pass", false) ? "pass" : "FAIL") : ""});
  };
  const json sig = tri.value("sigma", json::object());
  for (const char* group : {"bias", "scale_error"}) {
    const json v = tri.value(group, json::array());
    const json s = sig.value(group, json::array());
    const char* axes[] = {"x", "y", "z"};
    for (std::size_t i = 0; i < 3; ++i) {
      add(std::string(group) + "." + axes[i], i < v.size() ? v[i] : json(),
          i < s.size() ? s[i] : json());
    }
  }
  const json n = tri.value("nonorthogonality", json::object());
  const json ns = sig.value("nonorthogonality", json::object());
  for (const char* pair : {"xy", "xz", "yz"}) {
    add(std::string("nonorthogonality.") + pair, n.value(pair, json()), ns.value(pair, json()));
  }
}

}  // namespace

int cmd_result(Ctx& c) {
  auto r = c.client->request("GET", "/v1/sessions/" + c.o.id + "/result");
  if (!r) return fail(c, r.error().message);
  if (r->status >= 400) {
    const std::string message = "GET /v1/sessions/" + c.o.id + "/result: " + error_text(*r);
    if (!c.o.junit.empty()) {
      // CI still gets a report saying why there is no result.
      json session = json::object();
      if (auto s = c.client->request("GET", "/v1/sessions/" + c.o.id); s && s->status == 200)
        session = json::parse(s->body, nullptr, false);
      if (!write_file(c.o.junit, junit_from_session_error(c.o.id, session, message))) {
        return fail(c, "cannot write " + c.o.junit);
      }
    }
    return fail(c, message);
  }
  const json raw = json::parse(r->body, nullptr, false);
  if (!raw.is_object()) return fail(c, "the result of " + c.o.id + " is not a JSON object");
  if (!c.o.junit.empty() && !write_file(c.o.junit, junit_from_result(c.o.id, raw))) {
    return fail(c, "cannot write " + c.o.junit);
  }
  if (c.o.json) {
    c.out << terminal_safe_dump(raw, 2) << "\n";
    return 0;
  }
  const json doc = terminal_safe_json(raw);
  const json record = doc.value("record", json::object());
  const json judged = record.value("parameters", json::array());
  c.out << "session " << c.o.id << ": method " << cell(doc, "method") << ", angles "
        << cell(doc, "angles");
  if (record.contains("outcome")) c.out << ", outcome " << cell(record, "outcome");
  if (const auto reason = cell(record, "reason"); reason != "-") c.out << " (" << reason << ")";
  c.out << "\n";
  TextTable t({"PARAMETER", "VALUE", "SIGMA", "LIMIT", "JUDGED"});
  triad_rows(t, "accelerometer", doc, judged);
  triad_rows(t, "gyroscope", doc, judged);
  c.out << t.str();
  for (const char* triad : {"accelerometer", "gyroscope"}) {
    const json tri = doc.value(triad, json::object());
    if (tri.contains("rank")) {
      c.out << triad << ": rank " << cell(tri, "rank") << ", condition "
            << cell(tri, "condition_number") << ", residual rms " << cell(tri, "residual_rms");
      if (tri.contains("unobservable") && tri["unobservable"].is_array() &&
          !tri["unobservable"].empty()) {
        c.out << ", unobservable " << tri["unobservable"].dump();
      }
      c.out << "\n";
    }
  }
  if (!c.o.junit.empty()) c.out << "JUnit report written to " << c.o.junit << "\n";
  return 0;
}

}  // namespace calstand::standctl
