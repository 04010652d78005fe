#include "api/server/json_body.hpp"

#include <set>
#include <vector>

#include "api/server/printable.hpp"
#include "common/safe_text.hpp"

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
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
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

// Thrown out of the parser callback at the first key an object already has.
struct DuplicateKey {
  std::string path;
};

// Follows the parser through objects and arrays (nlohmann's callback reports events, not
// positions) so that a repeated key is refused with its path, "plan.step[2].angles_deg.outer".
// nlohmann itself keeps the last value silently; a client that sends two values meant one.
class DuplicateKeyCheck {
 public:
  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start:
        frames_.push_back({true, {}, {}, 0});
        break;
      case E::array_start:
        frames_.push_back({false, {}, {}, 0});
        break;
      case E::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) throw DuplicateKey{path()};
        break;
      }
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        element_done();
        break;
      case E::value:
        element_done();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;    // objects: the key being read
    std::size_t index;  // arrays: the element being read
  };
  void element_done() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.object)
        p += (p.empty() ? "" : ".") + f.key;
      else
        p += "[" + std::to_string(f.index) + "]";
    }
    return p;
  }
  std::vector<Frame> frames_;
};

// dut and label go into the index, every record and the operator's terminal.
std::optional<JsonBodyError> check_text_field(const nlohmann::json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end()) return std::nullopt;
  if (!it->is_string()) {
    return JsonBodyError{
        std::string("field '") + key + "': expected a string, got " + type_name(*it), std::nullopt,
        key};
  }
  const auto& text = it->get_ref<const std::string&>();
  if (text.size() > kMaxTextFieldBytes) {
    return JsonBodyError{std::string("field '") + key + "': " + std::to_string(text.size()) +
                             " bytes, at most " + std::to_string(kMaxTextFieldBytes),
                         std::nullopt, key};
  }
  if (const auto at = first_unprintable(text)) {
    return JsonBodyError{std::string("field '") + key + "': a control character at byte " +
                             std::to_string(*at + 1) + " (printable text only)",
                         std::nullopt, key};
  }
  return std::nullopt;
}

}  // namespace

std::variant<nlohmann::json, JsonBodyError> parse_json_object(std::string_view body) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    return JsonBodyError{"request body: empty, expected a JSON object", std::nullopt, std::nullopt};
  }
  if (nesting_depth(body) > kMaxJsonDepth) {
    return JsonBodyError{
        "request body: JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels",
        std::nullopt, std::nullopt};
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body, DuplicateKeyCheck{});
  } catch (const DuplicateKey& d) {
    return JsonBodyError{
        "request body: key '" + printable(d.path, 200) + "' appears twice (each key at most once)",
        std::nullopt, printable(d.path, 200)};
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 9: …";
    // the bracketed id means nothing to a client.
    std::string what = e.what();
    if (const auto p = what.find("] ");
        what.starts_with("[json.exception") && p != std::string::npos) {
      what = what.substr(p + 2);
    }
    return JsonBodyError{"request body: malformed JSON at byte " + std::to_string(e.byte) + ": " +
                             printable(what, 300),
                         e.byte, std::nullopt};
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number beyond a double ("1E400"); found by fuzz/fuzz_http_request,
    // it used to escape as a 500.
    std::string what = e.what();
    if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    return JsonBodyError{"request body: " + printable(what, 300), std::nullopt, std::nullopt};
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
    return JsonBodyError{"field 'plan': missing (a plan name or an inline plan object)",
                         std::nullopt, "plan"};
  }
  const bool plan_ok =
      (plan->is_string() && !plan->get_ref<const std::string&>().empty()) || plan->is_object();
  if (!plan_ok) {
    return JsonBodyError{
        std::string("field 'plan': expected a plan name or an inline plan object, got ") +
            (plan->is_string() ? "an empty string" : type_name(*plan)),
        std::nullopt, "plan"};
  }
  for (const char* key : {"dut", "label"}) {
    if (auto err = check_text_field(body, key)) return err;
  }
  return std::nullopt;
}

}  // namespace calstand::http
