#include "common/safe_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

json session_list(const json& body) {
  if (body.is_array()) return body;
  if (body.is_object() && body.contains("sessions") && body["sessions"].is_array())
    return body["sessions"];
  return json::array();
}

}  // namespace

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
    t.add({cell(s, "id"), cell(s, "state"), cell(s, "step") + "/" + cell(s, "steps"),
           cell(s, "plan"), cell(s, "dut"), cell(s, "label"), cell(s, "created"),
           s.contains("damaged") ? "damaged" : cell(s, "outcome")});
  }
  if (t.empty())
    c.out << "no sessions\n";
  else
    c.out << t.str();
  return 0;
}

}  // namespace calstand::standctl
