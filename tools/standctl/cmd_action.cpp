#include "common/safe_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

int cmd_action(Ctx& c, const std::string& action) {
  int code = 0;
  const auto r = call(c, "POST", "/v1/sessions/" + c.o.id + "/" + action, code);
  if (!r) return code;
  const json s = parse_body(c, *r);
  if (c.o.json) {
    c.out << terminal_safe_dump(s, 2) << "\n";
  } else {
    c.out << action << " " << c.o.id << ": "
          << (s.is_object() ? cell(s, "state") : terminal_safe(r->body));
    if (s.is_object() && s.contains("steps"))
      c.out << " (step " << cell(s, "step") << "/" << cell(s, "steps") << ")";
    c.out << "\n";
  }
  return 0;
}

}  // namespace calstand::standctl
