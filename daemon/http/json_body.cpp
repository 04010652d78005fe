#include "daemon/http/json_body.hpp"

#include "daemon/http/printable.hpp"

namespace calstand::http {

nlohmann::json JsonBodyError::to_json() const {
  nlohmann::json j{{"error", message}};
  if (byte) j["byte"] = *byte;
  if (field) j["field"] = *field;
  return j;
}

namespace {

// Maximum bracket nesting outside strings; stops counting once over the limit.
int nesting_depth(std::string_view text) {
  int depth = 0;
  int max_depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > max_depth) max_depth = depth;
      if (max_depth > kMaxJsonDepth) return max_depth;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

const char* type_name(const nlohmann::json& j) { return j.type_name(); }

}  // namespace

std::variant<nlohmann::json, JsonBodyError> parse_json_object(std::string_view body) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    return JsonBodyError{"request body: empty, expected a JSON object", std::nullopt, std::nullopt};
  }
  if (nesting_depth(body) > kMaxJsonDepth) {
    return JsonBodyError{"request body: JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                             " levels",
                         std::nullopt, std::nullopt};
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 9: …";
    // the bracketed id means nothing to a client.
    std::string what = e.what();
    if (const auto p = what.find("] "); what.starts_with("[json.exception") && p != std::string::npos) {
      what = what.substr(p + 2);
    }
    return JsonBodyError{"request body: malformed JSON at byte " + std::to_string(e.byte) + ": " + printable(what, 300),
                         e.byte, std::nullopt};
  }
  if (!j.is_object()) {
    return JsonBodyError{std::string("request body: expected a JSON object, got ") + type_name(j),
                         std::nullopt, std::nullopt};
  }
  return j;
}

std::optional<JsonBodyError> check_session_request(const nlohmann::json& body) {
  const auto plan = body.find("plan");
  if (plan == body.end()) {
    return JsonBodyError{"field 'plan': missing (a plan name or an inline plan object)", std::nullopt,
                         "plan"};
  }
  const bool plan_ok = (plan->is_string() && !plan->get_ref<const std::string&>().empty()) ||
                       plan->is_object();
  if (!plan_ok) {
    return JsonBodyError{std::string("field 'plan': expected a plan name or an inline plan object, got ") +
                             (plan->is_string() ? "an empty string" : type_name(*plan)),
                         std::nullopt, "plan"};
  }
  for (const char* key : {"dut", "label"}) {
    const auto it = body.find(key);
    if (it != body.end() && !it->is_string()) {
      return JsonBodyError{std::string("field '") + key + "': expected a string, got " + type_name(*it),
                           std::nullopt, key};
    }
  }
  return std::nullopt;
}

}  // namespace calstand::http
