#include <toml++/toml.h>

#include <sstream>

#include "common/read_file.hpp"
#include "common/safe_text.hpp"
#include "config/toml_prescan.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/session_follow.hpp"
#include "tools/standctl/subcommands.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

// The "plan" of POST /v1/sessions: a name, or the inline plan read from a TOML file.
std::optional<json> plan_field(Ctx& c, int& code) {
  const std::string& p = c.o.plan;
  const bool is_file = p.ends_with(".toml") || p.find('/') != std::string::npos;
  if (!is_file) return json(p);
  try {
    const auto read = read_file(p);
    if (!read) {
      code = fail(c, read.error().message);
      return std::nullopt;
    }
    const std::string& text = *read;
    if (auto hazard = config::toml_unicode_hazard(text, p)) {
      code = fail(c, hazard->what());
      return std::nullopt;
    }
    const toml::table tbl = toml::parse(text, p);
    std::ostringstream os;
    os << toml::json_formatter{tbl};
    return json::parse(os.str());
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    code = fail(c, p + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) +
                       ": " + std::string(e.description()));
  } catch (const json::exception& e) {
    code = fail(c, p + ": cannot convert the plan to JSON: " + e.what());
  }
  return std::nullopt;
}

}  // namespace

int cmd_calibrate(Ctx& c) {
  int code = 0;
  const auto plan = plan_field(c, code);
  if (!plan) return code;
  json body{{"plan", *plan}};
  if (!c.o.dut.empty()) body["dut"] = c.o.dut;
  if (!c.o.label.empty()) body["label"] = c.o.label;
  const auto r = call(c, "POST", "/v1/sessions", code, body.dump());
  if (!r) return code;
  const json j = parse_body(c, *r);
  const std::string id =
      j.is_object() && j.contains("id") && j["id"].is_string() ? j["id"].get<std::string>() : "";
  if (id.empty()) return fail(c, "the daemon's reply has no session id: " + r->body.substr(0, 200));
  if (c.o.json)
    c.out << terminal_safe_dump(j) << "\n";
  else
    c.out << "session " << id << " " << cell(j, "state") << ", plan " << cell(j, "plan") << ", "
          << cell(j, "steps") << " steps\n";
  if (!c.o.wait) return 0;
  return follow_session(c, id);
}

}  // namespace calstand::standctl
