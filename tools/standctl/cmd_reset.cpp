#include "common/safe_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

// POST /v1/stand/reset: 200 every fault cleared, 409 some remain (listed), 503 no table.
int cmd_reset(Ctx& c) {
  auto r = c.client->request("POST", "/v1/stand/reset");
  if (!r) return fail(c, r.error().message);
  const json j = parse_body(c, *r);
  if (c.o.json) c.out << terminal_safe_dump(j, 2) << "\n";
  if (!j.is_object() || !j.contains("cleared"))
    return fail(c, "POST /v1/stand/reset: " + error_text(*r));
  if (!c.o.json) {
    std::string cleared;
    for (const auto& a : j["cleared"])
      cleared += (cleared.empty() ? "" : ", ") + a.get<std::string>();
    c.out << "reset: cleared " << (cleared.empty() ? "nothing (no axis held a fault)" : cleared)
          << "\n";
    for (const auto& a : j.value("still_faulted", json::array()))
      c.out << "still faulted: " << cell(a, "axis") << ": " << cell(a, "reason") << "\n";
  }
  return r->status == 200 ? 0 : 1;
}

}  // namespace calstand::standctl
