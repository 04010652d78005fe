#pragma once
// Parsing a request body as JSON with an error a client can act on: where the text breaks
// (byte offset, as nlohmann reports it) or which field has the wrong type. Nesting deeper than
// kMaxJsonDepth is refused before parsing so that a hostile 1 MiB "[[[[…" can not exhaust the
// stack in the recursive parts of nlohmann (dump, comparison). A key that appears twice in one
// object is refused (nlohmann would keep the last value silently).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace calstand::http {

inline constexpr int kMaxJsonDepth = 64;
// dut and label: what an index column, a record and a terminal line can take.
inline constexpr std::size_t kMaxTextFieldBytes = 256;

struct JsonBodyError {
  std::string message;               // complete sentence for {"error": …}
  std::optional<std::size_t> byte;   // 1-based offset of the failure, when known
  std::optional<std::string> field;  // the offending key (a path when nested), when known
  nlohmann::json to_json() const;
};

// The body parsed as a JSON object, or the reason it is not one.
std::variant<nlohmann::json, JsonBodyError> parse_json_object(std::string_view body);

// The request of POST /v1/sessions checked for shape (docs/api.md): "plan" is a plan name or an
// inline plan object, "dut" and "label" are strings when present, each at most
// kMaxTextFieldBytes of printable UTF-8 (no control characters: they would reach terminals).
// Deeper checks (does the plan exist, is it observable) are the backend's (404/422).
std::optional<JsonBodyError> check_session_request(const nlohmann::json& body);

}  // namespace calstand::http
