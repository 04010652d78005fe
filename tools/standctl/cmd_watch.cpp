// standctl watch ID: attaches to a session, whoever started it, and follows it as
// `calibrate --wait` does (session_follow.hpp); a finished session prints how it ended and
// exits at once, with the same exit codes.
#include "tools/standctl/session_follow.hpp"
#include "tools/standctl/subcommands.hpp"

namespace calstand::standctl {

int cmd_watch(Ctx& c) {
  int code = 0;
  const auto r = call(c, "GET", "/v1/sessions/" + c.o.id, code);
  if (!r) return code;
  const nlohmann::json j = parse_body(c, *r);
  const std::string state = j.is_object() ? j.value("state", "") : "";
  if (state == "done" || state == "failed" || state == "aborted" || state == "interrupted")
    return report_end(c, c.o.id, j);
  return follow_session(c, c.o.id);
}

}  // namespace calstand::standctl
