// standctl plans [NAME]: the plans in the daemon's plans_dirs with what they resolve on this
// stand (GET /v1/plans), or one plan's planned steps (GET /v1/plans/NAME); --json prints the
// reply.
#include "tools/standctl/plan_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"

namespace calstand::standctl {

int cmd_plans(Ctx& c) {
  int code = 0;
  const std::string target = c.o.plan.empty() ? "/v1/plans" : "/v1/plans/" + c.o.plan;
  const auto r = call(c, "GET", target, code);
  if (!r) return code;
  const nlohmann::json j = parse_body(c, *r);
  if (c.o.json)
    c.out << terminal_safe_dump(j, 2) << "\n";
  else
    c.out << (c.o.plan.empty() ? plans_text(j) : plan_text(j));
  return 0;
}

}  // namespace calstand::standctl
