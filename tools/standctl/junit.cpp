#include "tools/standctl/junit.hpp"

#include <cstdio>
#include <vector>

#include "common/xml_escape.hpp"

namespace calstand::standctl {

namespace {

std::string str(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  return it->is_string() ? it->get<std::string>() : it->dump();
}

std::string num(const nlohmann::json& v) {
  if (!v.is_number()) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
  return buf;
}

struct Case {
  std::string classname, name, out;
  std::string failure_type, failure_message;  // empty: passed
  bool error = false;
};

std::string render(std::string_view suite, const nlohmann::json& record,
                   const std::vector<Case>& cases) {
  int failures = 0;
  int errors = 0;
  for (const auto& c : cases) {
    if (c.failure_type.empty()) continue;
    (c.error ? errors : failures) += 1;
  }
  const std::string counts = "tests=\"" + std::to_string(cases.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"" + std::to_string(errors) +
                             "\"";
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"calstand\" " + counts + ">\n";
  x += "  <testsuite name=\"" + xml_escape(suite) + "\" " + counts;
  if (const auto t = str(record, "ended"); !t.empty()) x += " timestamp=\"" + xml_escape(t) + "\"";
  if (const auto h = str(record, "station"); !h.empty()) x += " hostname=\"" + xml_escape(h) + "\"";
  x += ">\n    <properties>\n";
  for (const char* key :
       {"id", "dut", "label", "station", "plan", "software_version", "config_sha256", "started",
        "ended", "outcome", "reason", "state", "error"}) {
    const auto v = str(record, key);
    if (!v.empty())
      x += "      <property name=\"" + std::string(key) + "\" value=\"" + xml_escape(v) + "\"/>\n";
  }
  x += "    </properties>\n";
  for (const auto& c : cases) {
    x += "    <testcase classname=\"" + xml_escape(c.classname) + "\" name=\"" +
         xml_escape(c.name) + "\" time=\"0\"";
    if (c.failure_type.empty() && c.out.empty()) {
      x += "/>\n";
      continue;
    }
    x += ">\n";
    if (!c.failure_type.empty()) {
      const char* tag = c.error ? "error" : "failure";
      x += "      <" + std::string(tag) + " type=\"" + xml_escape(c.failure_type) +
           "\" message=\"" + xml_escape(c.failure_message) + "\"/>\n";
    }
    if (!c.out.empty()) x += "      <system-out>" + xml_escape(c.out) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace

std::string junit_from_result(std::string_view session_id, const nlohmann::json& result) {
  const nlohmann::json record =
      result.is_object() && result.contains("record") && result["record"].is_object()
          ? result["record"]
          : nlohmann::json{{"id", std::string(session_id)}};
  std::vector<Case> cases;
  const auto params = record.find("parameters");
  if (params != record.end() && params->is_array() && !params->empty()) {
    for (const auto& p : *params) {
      Case c;
      c.classname = "calstand." + str(p, "triad");
      c.name = str(p, "parameter");
      const auto value = p.value("value", nlohmann::json());
      const auto limit = p.value("limit", nlohmann::json());
      c.out = "value=" + num(value) + " sigma=" + num(p.value("sigma", nlohmann::json())) +
              " limit=±" + num(limit);
      if (!p.value("pass", false)) {
        if (value.is_number()) {
          c.failure_type = "limit";
          c.failure_message = "|" + num(value) + "| exceeds the limit " + num(limit);
        } else {
          c.failure_type = "unobservable";
          c.failure_message = "not estimated: the plan leaves it unobservable";
        }
      }
      cases.push_back(std::move(c));
    }
  } else {
    // No limits in the plan: the session's outcome is what CI can judge.
    Case c;
    c.classname = "calstand.session";
    c.name = "outcome";
    const auto outcome = str(record, "outcome");
    c.out = "outcome=" + (outcome.empty() ? std::string("unknown") : outcome);
    if (outcome != "pass") {
      c.failure_type = "outcome";
      c.failure_message = "session outcome " +
                          (outcome.empty() ? std::string("unknown") : outcome) +
                          (str(record, "reason").empty() ? "" : ": " + str(record, "reason"));
    }
    cases.push_back(std::move(c));
  }
  const auto plan = str(record, "plan");
  return render("calstand." + (plan.empty() ? std::string(session_id) : plan), record, cases);
}

std::string junit_from_session_error(std::string_view session_id, const nlohmann::json& session,
                                     std::string_view reason) {
  nlohmann::json record = session.is_object() ? session : nlohmann::json::object();
  if (!record.contains("id")) record["id"] = std::string(session_id);
  Case c;
  c.classname = "calstand.session";
  c.name = "result";
  c.failure_type = "no-result";
  c.failure_message = std::string(reason);
  c.error = true;
  const auto plan = str(record, "plan");
  return render("calstand." + (plan.empty() ? std::string(session_id) : plan), record, {c});
}

}  // namespace calstand::standctl
