#include "common/durable_file.hpp"
#include "common/safe_text.hpp"
#include "tools/standctl/junit.hpp"
#include "tools/standctl/result_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

// A JUnit report replaces the old one whole: a CI job never reads half a report.
bool write_file(const std::string& path, const std::string& text) {
  return write_file_durably(path, text, 0666).ok();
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
  c.out << result_text(c.o.id, doc);
  if (!c.o.junit.empty()) c.out << "JUnit report written to " << c.o.junit << "\n";
  return 0;
}

}  // namespace calstand::standctl
