#include "tools/standctl/command_context.hpp"

#include "common/safe_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

// Messages often carry the daemon's words (its error text): made terminal-safe here.
int fail(Ctx& c, const std::string& message) {
  c.err << "standctl: " << terminal_safe(message) << "\n";
  return 1;
}

std::string error_text(const ApiResponse& r) {
  const auto j = json::parse(r.body, nullptr, false);
  std::string m = j.is_object() && j.contains("error") && j["error"].is_string()
                      ? j["error"].get<std::string>()
                      : r.body;
  if (m.empty()) m = "(no message)";
  return "HTTP " + std::to_string(r.status) + ": " + m;
}

std::optional<ApiResponse> call(Ctx& c, std::string_view method, std::string_view target, int& code,
                                const std::optional<std::string>& body) {
  auto r = c.client->request(method, target, body);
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

json safe_for(const Ctx& c, const json& j) { return c.o.json ? j : terminal_safe_json(j); }
json parse_body(const Ctx& c, const ApiResponse& r) {
  return safe_for(c, json::parse(r.body, nullptr, false));
}

std::string cell(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "-";
  if (it->is_string()) return it->get<std::string>().empty() ? "-" : it->get<std::string>();
  if (it->is_boolean()) return it->get<bool>() ? "yes" : "no";
  if (it->is_number()) return format_number(it->get<double>());
  return it->dump();
}

}  // namespace calstand::standctl
