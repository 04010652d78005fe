#include "common/safe_text.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

namespace {

void print_session(Ctx& c, const json& s) {
  TextTable t({"FIELD", "VALUE"});
  for (const char* key : {"id", "state", "plan", "dut", "label", "created", "started", "ended",
                          "outcome", "error", "prompt", "damaged"}) {
    if (s.contains(key)) t.add({key, cell(s, key)});
    if (std::string(key) == "state") {
      t.add({"step", cell(s, "step") + "/" + cell(s, "steps")});
      if (s.contains("eta_s") && s["eta_s"].is_number())
        t.add({"eta", format_duration(s["eta_s"].get<double>())});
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

}  // namespace

int cmd_show(Ctx& c) {
  int code = 0;
  const auto r = call(c, "GET", "/v1/sessions/" + c.o.id, code);
  if (!r) return code;
  const json s = parse_body(c, *r);
  if (c.o.json)
    c.out << terminal_safe_dump(s, 2) << "\n";
  else
    print_session(c, s);
  return 0;
}

}  // namespace calstand::standctl
