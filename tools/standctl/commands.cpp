#include "tools/standctl/commands.hpp"

#include <CLI/CLI.hpp>
#include <toml++/toml.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/durable_file.hpp"
#include "common/read_file.hpp"
#include "common/safe_text.hpp"
#include "common/token_file.hpp"
#include "config/toml_prescan.hpp"
#include "drivers/serial_port_list/serial_port_list.hpp"
#include "tools/standctl/api_client.hpp"
#include "tools/standctl/junit.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

namespace {

using nlohmann::json;

constexpr const char* kDefaultApi = "unix:/run/standd/api.sock";
constexpr const char* kDefaultTokenFile = "/etc/standd/token";

struct Options {
  std::string api;
  std::string token_file;
  bool json = false;
  std::string id;
  std::string plan;
  std::string dut;
  std::string label;
  bool wait = false;
  std::string junit;
};

// What a command hands back: the exit code, having printed what it had to.
struct Ctx {
  const Options& o;
  std::ostream& out;
  std::ostream& err;
  bool tty;
  std::optional<ApiClient> client;
};

// Messages often carry the daemon's words (its error text): made terminal-safe here.
int fail(Ctx& c, const std::string& message) {
  c.err << "standctl: " << terminal_safe(message) << "\n";
  return 1;
}

std::string error_text(const ApiResponse& r) {
  const auto j = json::parse(r.body, nullptr, false);
  std::string m = j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>() : r.body;
  if (m.empty()) m = "(no message)";
  return "HTTP " + std::to_string(r.status) + ": " + m;
}

// A call whose error status ends the command: the response on success (status < 400).
std::optional<ApiResponse> call(Ctx& c, std::string_view method, std::string_view target, int& code,
                                std::optional<std::string> body = std::nullopt) {
  auto r = c.client->request(method, target, std::move(body));
  if (!r) {
    code = fail(c, r.error().message);
    return std::nullopt;
  }
  if (r->status >= 400) {
    code = fail(c, std::string(method) + " " + std::string(target) + ": " + error_text(*r));
    return std::nullopt;
  }
  return std::move(*r);
}

// The daemon's JSON as standctl works with it: exact for --json (printed with
// terminal_safe_dump), every string terminal-safe for tables and messages.
json safe_for(const Ctx& c, json j) { return c.o.json ? j : terminal_safe_json(j); }
json parse_body(const Ctx& c, const ApiResponse& r) { return safe_for(c, json::parse(r.body, nullptr, false)); }

std::string cell(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "-";
  if (it->is_string()) return it->get<std::string>().empty() ? "-" : it->get<std::string>();
  if (it->is_boolean()) return it->get<bool>() ? "yes" : "no";
  if (it->is_number()) return format_number(it->get<double>());
  return it->dump();
}

// ---- commands ----

int cmd_status(Ctx& c) {
  int code = 0;
  // 503 from /v1/health is an answer: the stand is degraded, and status says why.
  auto health = c.client->request("GET", "/v1/health");
  if (!health) return fail(c, health.error().message);
  if (health->status >= 400 && health->status != 503)
    return fail(c, "GET /v1/health: " + error_text(*health));
  const auto stand = call(c, "GET", "/v1/stand", code);
  if (!stand) return code;
  const json h = parse_body(c, *health);
  const json s = parse_body(c, *stand);
  if (c.o.json) {
    c.out << terminal_safe_dump(json{{"health", h}, {"stand", s}}, 2) << "\n";
    return 0;
  }
  c.out << "standd " << cell(h, "version") << " at " << c.client->address() << ", station " << cell(h, "station")
        << ", " << (h.value("busy", false) ? "busy" : "idle") << ", " << cell(h, "status") << "\n";
  for (const auto& p : h.value("problems", json::array()))
    if (p.is_string()) c.out << "  problem: " << p.get<std::string>() << "\n";
  const json table = s.value("table", json::object());
  c.out << "table: " << (table.value("connected", false) ? "connected" : "not connected");
  if (const auto e = cell(table, "error"); e != "-") c.out << " (" << e << ")";
  c.out << ", Modbus errors " << cell(table, "modbus_errors") << "\n";
  TextTable axes({"AXIS", "ENCODER_DEG", "IN_POSITION", "FAULT", "INTERLOCK_OK", "MIN_DEG", "MAX_DEG"});
  if (table.contains("axes") && table["axes"].is_object()) {
    for (const auto& [name, a] : table["axes"].items()) {
      axes.add({name, cell(a, "encoder_deg"), cell(a, "in_position"), cell(a, "fault"), cell(a, "interlock_ok"),
                cell(a, "min_deg"), cell(a, "max_deg")});
    }
  }
  if (!axes.empty()) c.out << axes.str();
  const json imu = s.value("imu", json::object());
  c.out << "imu: " << cell(imu, "source") << ", " << cell(imu, "rate_hz") << " Hz, frames " << cell(imu, "frames")
        << ", samples " << cell(imu, "samples") << ", errors " << cell(imu, "errors") << ", lost " << cell(imu, "lost");
  if (imu.contains("last_sample_age_s") && imu["last_sample_age_s"].is_number()) {
    c.out << ", last sample " << format_number(imu["last_sample_age_s"].get<double>()) << " s ago";
  }
  c.out << "\n";
  if (const auto e = cell(imu, "last_error"); e != "-") c.out << "imu last error: " << e << "\n";
  return 0;
}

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
    code = fail(c, p + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " +
                       std::string(e.description()));
  } catch (const json::exception& e) {
    code = fail(c, p + ": cannot convert the plan to JSON: " + e.what());
  }
  return std::nullopt;
}

int wait_for_end(Ctx& c, const std::string& id) {
  std::string last_line;
  std::string last_prompt;
  bool drew = false;
  json last;
  const auto r = c.client->stream_events("/v1/sessions/" + id + "/events", [&](const http::SseEvent& e) {
    const json data = safe_for(c, json::parse(e.data, nullptr, false));
    if (c.o.json) {
      c.out << terminal_safe_dump(json{{"event", e.event}, {"data", data}}) << "\n" << std::flush;
    } else {
      const Progress p = progress_from_json(data);
      const std::string line = c.tty ? progress_bar(p) : progress_line(id, p);
      if (e.event == "step" && data.is_object() && data.contains("live")) {
        // One line per finished step on the live estimate, above the bar on a terminal.
        if (const std::string l = live_summary(data["live"]); !l.empty()) {
          if (c.tty) c.out << "\r\x1b[K" << l << "\n";
          else c.out << "session " << id << ": " << l << "\n";
          last_line.clear();
        }
      }
      if (line != last_line) {
        if (c.tty) c.out << "\r\x1b[K" << line << std::flush;
        else c.out << line << "\n" << std::flush;
        drew = true;
        last_line = line;
      }
      if (p.state == "waiting" && !p.prompt.empty() && p.prompt != last_prompt) {
        c.out << (c.tty ? "\n" : "") << "operator: " << p.prompt << "  (then: standctl confirm " << id << ")\n"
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
  const std::string outcome = last.contains("outcome") && last["outcome"].is_string() ? last["outcome"].get<std::string>() : "";
  if (c.o.json) c.out << terminal_safe_dump(last) << "\n";
  else c.out << "session " << id << " " << state << (outcome.empty() ? "" : " (" + outcome + ")") << "\n";
  if (state != "done") return fail(c, "session " + id + " ended " + state + (last.value("error", "").empty() ? "" : ": " + last.value("error", "")));
  if (!outcome.empty() && outcome != "pass") return fail(c, "session " + id + " outcome " + outcome);
  return 0;
}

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
  const std::string id = j.is_object() && j.contains("id") && j["id"].is_string() ? j["id"].get<std::string>() : "";
  if (id.empty()) return fail(c, "the daemon's reply has no session id: " + r->body.substr(0, 200));
  if (c.o.json) c.out << terminal_safe_dump(j) << "\n";
  else c.out << "session " << id << " " << cell(j, "state") << ", plan " << cell(j, "plan") << ", " << cell(j, "steps")
             << " steps\n";
  if (!c.o.wait) return 0;
  return wait_for_end(c, id);
}

json session_list(const json& body) {
  if (body.is_array()) return body;
  if (body.is_object() && body.contains("sessions") && body["sessions"].is_array()) return body["sessions"];
  return json::array();
}

int cmd_sessions(Ctx& c) {
  int code = 0;
  const auto r = call(c, "GET", "/v1/sessions", code);
  if (!r) return code;
  const json body = parse_body(c, *r);
  if (c.o.json) {
    c.out << terminal_safe_dump(body, 2) << "\n";
    return 0;
  }
  TextTable t({"ID", "STATE", "STEP", "PLAN", "DUT", "LABEL", "CREATED", "OUTCOME"});
  for (const auto& s : session_list(body)) {
    // A session whose files recovery found damaged says so where its outcome would be.
    t.add({cell(s, "id"), cell(s, "state"), cell(s, "step") + "/" + cell(s, "steps"), cell(s, "plan"), cell(s, "dut"),
           cell(s, "label"), cell(s, "created"), s.contains("damaged") ? "damaged" : cell(s, "outcome")});
  }
  if (t.empty()) c.out << "no sessions\n";
  else c.out << t.str();
  return 0;
}

void print_session(Ctx& c, const json& s) {
  TextTable t({"FIELD", "VALUE"});
  for (const char* key : {"id", "state", "plan", "dut", "label", "created", "started", "ended", "outcome", "error",
                          "prompt", "damaged"}) {
    if (s.contains(key)) t.add({key, cell(s, key)});
    if (std::string(key) == "state") {
      t.add({"step", cell(s, "step") + "/" + cell(s, "steps")});
      if (s.contains("eta_s") && s["eta_s"].is_number()) t.add({"eta", format_duration(s["eta_s"].get<double>())});
    }
  }
  if (s.contains("stopped_early") && s["stopped_early"].is_object())
    t.add({"stopped_early", "after " + cell(s["stopped_early"], "after_steps") + " steps, " +
                                cell(s["stopped_early"], "steps_skipped") + " skipped"});
  c.out << t.str();
  if (s.contains("live") && s["live"].is_object()) {
    c.out << "\n" << live_summary(s["live"]) << "\n";
    TextTable lt({"PARAMETER", "LIVE", "SIGMA", "TARGET"});
    for (auto& row : live_rows(s["live"])) lt.add(std::move(row));
    if (!lt.empty()) c.out << lt.str();
  }
}

int cmd_show(Ctx& c) {
  int code = 0;
  const auto r = call(c, "GET", "/v1/sessions/" + c.o.id, code);
  if (!r) return code;
  const json s = parse_body(c, *r);
  if (c.o.json) c.out << terminal_safe_dump(s, 2) << "\n";
  else print_session(c, s);
  return 0;
}

int cmd_action(Ctx& c, const std::string& action) {
  int code = 0;
  const auto r = call(c, "POST", "/v1/sessions/" + c.o.id + "/" + action, code);
  if (!r) return code;
  const json s = parse_body(c, *r);
  if (c.o.json) {
    c.out << terminal_safe_dump(s, 2) << "\n";
  } else {
    c.out << action << " " << c.o.id << ": " << (s.is_object() ? cell(s, "state") : terminal_safe(r->body));
    if (s.is_object() && s.contains("steps")) c.out << " (step " << cell(s, "step") << "/" << cell(s, "steps") << ")";
    c.out << "\n";
  }
  return 0;
}

// POST /v1/stand/reset: 200 every fault cleared, 409 some remain (listed), 503 no table.
int cmd_reset(Ctx& c) {
  auto r = c.client->request("POST", "/v1/stand/reset");
  if (!r) return fail(c, r.error().message);
  const json j = parse_body(c, *r);
  if (c.o.json) c.out << terminal_safe_dump(j, 2) << "\n";
  if (!j.is_object() || !j.contains("cleared")) return fail(c, "POST /v1/stand/reset: " + error_text(*r));
  if (!c.o.json) {
    std::string cleared;
    for (const auto& a : j["cleared"]) cleared += (cleared.empty() ? "" : ", ") + a.get<std::string>();
    c.out << "reset: cleared " << (cleared.empty() ? "nothing (no axis held a fault)" : cleared) << "\n";
    for (const auto& a : j.value("still_faulted", json::array()))
      c.out << "still faulted: " << cell(a, "axis") << ": " << cell(a, "reason") << "\n";
  }
  return r->status == 200 ? 0 : 1;
}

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
    const auto num = [](const json& v) { return v.is_number() ? format_number(v.get<double>()) : std::string("-"); };
    t.add({triad + "." + name, num(value), num(sigma), j ? num(j->value("limit", json())) : "",
           j ? (j->value("pass", false) ? "pass" : "FAIL") : ""});
  };
  const json sig = tri.value("sigma", json::object());
  for (const char* group : {"bias", "scale_error"}) {
    const json v = tri.value(group, json::array());
    const json s = sig.value(group, json::array());
    const char* axes[] = {"x", "y", "z"};
    for (std::size_t i = 0; i < 3; ++i) {
      add(std::string(group) + "." + axes[i], i < v.size() ? v[i] : json(), i < s.size() ? s[i] : json());
    }
  }
  const json n = tri.value("nonorthogonality", json::object());
  const json ns = sig.value("nonorthogonality", json::object());
  for (const char* pair : {"xy", "xz", "yz"}) {
    add(std::string("nonorthogonality.") + pair, n.value(pair, json()), ns.value(pair, json()));
  }
}

int cmd_result(Ctx& c) {
  auto r = c.client->request("GET", "/v1/sessions/" + c.o.id + "/result");
  if (!r) return fail(c, r.error().message);
  if (r->status >= 400) {
    const std::string message = "GET /v1/sessions/" + c.o.id + "/result: " + error_text(*r);
    if (!c.o.junit.empty()) {
      // CI still gets a report saying why there is no result.
      json session = json::object();
      if (auto s = c.client->request("GET", "/v1/sessions/" + c.o.id); s && s->status == 200) session = json::parse(s->body, nullptr, false);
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
  c.out << "session " << c.o.id << ": method " << cell(doc, "method") << ", angles " << cell(doc, "angles");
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
      c.out << triad << ": rank " << cell(tri, "rank") << ", condition " << cell(tri, "condition_number")
            << ", residual rms " << cell(tri, "residual_rms");
      if (tri.contains("unobservable") && tri["unobservable"].is_array() && !tri["unobservable"].empty()) {
        c.out << ", unobservable " << tri["unobservable"].dump();
      }
      c.out << "\n";
    }
  }
  if (!c.o.junit.empty()) c.out << "JUnit report written to " << c.o.junit << "\n";
  return 0;
}

int cmd_ports(Ctx& c) {
  const auto ports = drivers::list_serial_ports();
  if (!ports) return fail(c, ports.error().message);
  if (c.o.json) {
    json a = json::array();
    for (const auto& p : *ports) {
      json j{{"path", p.path}, {"description", p.description}, {"transport", p.transport}};
      if (p.usb_vid) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%04x:%04x", *p.usb_vid, p.usb_pid.value_or(0));
        j["usb"] = {{"vid_pid", buf}, {"serial", p.usb_serial}, {"manufacturer", p.usb_manufacturer},
                    {"product", p.usb_product}};
      }
      a.push_back(std::move(j));
    }
    c.out << terminal_safe_dump(a, 2) << "\n";
    return 0;
  }
  TextTable t({"PORT", "VID:PID", "SERIAL", "DESCRIPTION"});
  for (const auto& p : *ports) {
    std::string vp = "-";
    if (p.usb_vid) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%04x:%04x", *p.usb_vid, p.usb_pid.value_or(0));
      vp = buf;
    }
    t.add({p.path, vp, p.usb_serial.empty() ? "-" : p.usb_serial, p.description.empty() ? "-" : p.description});
  }
  if (t.empty()) c.out << "no serial ports\n";
  else c.out << t.str();
  return 0;
}

}  // namespace

int standctl_main(int argc, char** argv, std::ostream& out, std::ostream& err, bool tty) {
  Options o;
  if (const char* env = std::getenv("STANDD_API"); env && *env) o.api = env;
  else o.api = kDefaultApi;

  CLI::App app{"standctl: operate standd, the IMU calibration stand daemon"};
  app.fallthrough();
  app.require_subcommand(1, 1);
  app.add_option("--api", o.api, "standd API address, unix:PATH or tcp:HOST:PORT (default $STANDD_API, else " +
                                     std::string(kDefaultApi) + ")");
  app.add_option("--token-file", o.token_file,
                 "file holding the bearer token (default $STANDD_TOKEN_FILE, else /etc/standd/token for tcp)");
  app.add_flag("--json", o.json, "print the daemon's JSON instead of tables");

  auto* status = app.add_subcommand("status", "daemon, table and IMU state");
  auto* calibrate = app.add_subcommand("calibrate", "start a calibration session");
  calibrate->add_option("--plan", o.plan, "plan name (in the daemon's plans_dirs) or a plan FILE.toml")->required();
  calibrate->add_option("--dut", o.dut, "serial number of the device under test");
  calibrate->add_option("--label", o.label, "free text stored with the session");
  calibrate->add_flag("--wait", o.wait, "follow the session with a live progress bar until it ends");
  auto* sessions = app.add_subcommand("sessions", "list sessions");
  auto* show = app.add_subcommand("show", "one session's state");
  auto* abort = app.add_subcommand("abort", "abort a session (the table stops)");
  auto* resume = app.add_subcommand("resume", "resume an interrupted session at its next step");
  auto* confirm = app.add_subcommand("confirm", "confirm a prompt step (the operator has done it)");
  auto* result = app.add_subcommand("result", "a finished session's calibration");
  result->add_option("--junit", o.junit, "also write a JUnit XML report, one test case a parameter");
  for (auto* sub : {show, abort, resume, confirm, result}) sub->add_option("ID", o.id, "session id")->required();
  auto* ports = app.add_subcommand("ports", "serial ports of this machine (USB VID:PID, serial number)");
  auto* reset = app.add_subcommand("reset", "clear the drives' latched faults (command.reset, audit-logged)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? 0 : 2;
  }

  Ctx c{o, out, err, tty, std::nullopt};
  if (ports->parsed()) return cmd_ports(c);

  std::optional<std::string> token;
  std::string token_path = o.token_file;
  if (token_path.empty()) {
    if (const char* env = std::getenv("STANDD_TOKEN_FILE"); env && *env) token_path = env;
  }
  const bool tcp = o.api.starts_with("tcp:");
  if (token_path.empty() && tcp && ::access(kDefaultTokenFile, R_OK) == 0) token_path = kDefaultTokenFile;
  if (!token_path.empty()) {
    // The same reader as standd's: what one accepts, the other does (common/token_file.hpp).
    auto file = read_token_file(token_path, /*strict=*/false);
    if (!file) return fail(c, file.error().message);
    if (file->warning) err << "standctl: warning: " << *file->warning << "\n";
    token = std::move(file->token);
  }
  auto client = ApiClient::create(o.api, token);
  if (!client) {
    err << "standctl: " << client.error().message << "\n";
    return 2;
  }
  c.client.emplace(std::move(*client));

  if (status->parsed()) return cmd_status(c);
  if (calibrate->parsed()) return cmd_calibrate(c);
  if (sessions->parsed()) return cmd_sessions(c);
  if (show->parsed()) return cmd_show(c);
  if (abort->parsed()) return cmd_action(c, "abort");
  if (resume->parsed()) return cmd_action(c, "resume");
  if (confirm->parsed()) return cmd_action(c, "confirm");
  if (result->parsed()) return cmd_result(c);
  if (reset->parsed()) return cmd_reset(c);
  return 2;
}

}  // namespace calstand::standctl
