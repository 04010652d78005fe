#include <toml++/toml.h>

#include <sstream>

#include "common/read_file.hpp"
#include "common/safe_text.hpp"
#include "config/toml_prescan.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/sanitize.hpp"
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

int wait_for_end(Ctx& c, const std::string& id) {
  std::string last_line;
  std::string last_prompt;
  LiveLinePrinter live_lines;  // a live line only when it changed
  bool drew = false;
  json last;
  const auto r = c.client->stream_events("/v1/sessions/" + id + "/events", [&](const http::SseEvent&
                                                                                   e) {
    const json data = safe_for(c, json::parse(e.data, nullptr, false));
    if (c.o.json) {
      c.out << terminal_safe_dump(json{{"event", e.event}, {"data", data}}) << "\n" << std::flush;
    } else {
      const Progress p = progress_from_json(data);
      const std::string line = c.tty ? progress_bar(p) : progress_line(id, p);
      if (e.event == "step" && data.is_object() && data.contains("live")) {
        // One line per finished step on the live estimate, above the bar on a terminal.
        if (const std::string l = live_lines.changed(data["live"]); !l.empty()) {
          if (c.tty)
            c.out << "\r\x1b[K" << l << "\n";
          else
            c.out << "session " << id << ": " << l << "\n";
          last_line.clear();
        }
      }
      if (line != last_line) {
        if (c.tty)
          c.out << "\r\x1b[K" << line << std::flush;
        else
          c.out << line << "\n" << std::flush;
        drew = true;
        last_line = line;
      }
      if (p.state == "waiting" && !p.prompt.empty() && p.prompt != last_prompt) {
        c.out << (c.tty ? "\n" : "") << "operator: " << p.prompt << "  (then: standctl confirm "
              << id << ")\n"
              << std::flush;
        last_prompt = p.prompt;
        last_line.clear();
      }
    }
    if (data.is_object()) last = data;
    return e.event != http::kSseEndEvent;
  });
  if (c.tty && drew && !c.o.json) c.out << "\n";
  if (!r) return fail(c, r.error().message);
  if (r->status != 200) return fail(c, "GET /v1/sessions/" + id + "/events: " + error_text(*r));
  // The final view, as the daemon now has it (the stream may have been cut short).
  int code = 0;
  if (const auto s = call(c, "GET", "/v1/sessions/" + id, code)) {
    const json j = parse_body(c, *s);
    if (j.is_object()) last = j;
  } else {
    return code;
  }
  const std::string state = last.value("state", "");
  const std::string outcome = last.contains("outcome") && last["outcome"].is_string()
                                  ? last["outcome"].get<std::string>()
                                  : "";
  if (c.o.json)
    c.out << terminal_safe_dump(last) << "\n";
  else
    c.out << "session " << id << " " << state << (outcome.empty() ? "" : " (" + outcome + ")")
          << "\n";
  if (state != "done")
    return fail(c, "session " + id + " ended " + state +
                       (last.value("error", "").empty() ? "" : ": " + last.value("error", "")));
  if (!outcome.empty() && outcome != "pass")
    return fail(c, "session " + id + " outcome " + outcome);
  return 0;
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
  return wait_for_end(c, id);
}

}  // namespace calstand::standctl
