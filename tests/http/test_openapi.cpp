// docs/openapi.yaml (as the build turned it into api::openapi_json()) against the router's
// route table: every route served is described with its method, nothing is described that is
// not served, every operation says what each of its statuses carries, every $ref resolves, and
// GET /v1/openapi.json serves exactly this document.

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio.hpp>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "api/openapi_document.hpp"
#include "api/server/router.hpp"
#include "fake_backend.hpp"

namespace calstand {
namespace {

using nlohmann::json;

const json& document() {
  static const json doc = json::parse(api::openapi_json());
  return doc;
}

const std::set<std::string> kHttpMethods{"get",  "put",     "post",  "delete",
                                         "head", "options", "patch", "trace"};

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string upper(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return out;
}

// A local reference "#/components/…" into the document, or nullptr when it does not resolve.
const json* resolve(const std::string& ref) {
  if (!ref.starts_with("#/")) return nullptr;
  const json::json_pointer pointer(ref.substr(1));
  if (!document().contains(pointer)) return nullptr;
  return &document().at(pointer);
}

// An object that may be a {"$ref": …} to its definition.
const json& deref(const json& j) {
  if (j.is_object() && j.contains("$ref")) {
    const json* target = resolve(j["$ref"].get<std::string>());
    if (target) return *target;
  }
  return j;
}

void collect_refs(const json& j, const std::string& where, std::vector<std::string>& bad) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (key == "$ref" && value.is_string() && !resolve(value.get<std::string>()))
        bad.push_back(where + ": " + value.get<std::string>());
      collect_refs(value, where + "/" + key, bad);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      collect_refs(j[i], where + "/" + std::to_string(i), bad);
  }
}

TEST(OpenApi, IsAnOpenApi31Document) {
  const json& doc = document();
  ASSERT_TRUE(doc.is_object());
  ASSERT_TRUE(doc.contains("openapi") && doc["openapi"].is_string());
  EXPECT_TRUE(std::regex_match(doc["openapi"].get<std::string>(), std::regex(R"(3\.1\.\d+)")))
      << doc["openapi"];
  EXPECT_TRUE(doc.contains("info") && doc["info"].contains("title") &&
              doc["info"].contains("version"));
  EXPECT_TRUE(doc.contains("paths") && doc["paths"].is_object());
}

TEST(OpenApi, EveryRouteOfTheRouterIsDescribed) {
  const json& paths = document().at("paths");
  for (const auto& r : http::Router::routes()) {
    const std::string path(r.path);
    ASSERT_TRUE(paths.contains(path)) << r.method << " " << path << " is served, not described";
    EXPECT_TRUE(paths[path].contains(lower(r.method)))
        << r.method << " " << path << " is served, but the document lacks the method";
  }
}

TEST(OpenApi, EveryDescribedOperationIsARoute) {
  std::set<std::pair<std::string, std::string>> served;
  for (const auto& r : http::Router::routes())
    served.emplace(std::string(r.method), std::string(r.path));
  for (const auto& [path, item] : document().at("paths").items()) {
    int operations = 0;
    for (const auto& [key, op] : item.items()) {
      if (!kHttpMethods.count(key)) continue;
      ++operations;
      EXPECT_TRUE(served.count({upper(key), path}))
          << upper(key) << " " << path << " is described, the router does not serve it";
    }
    EXPECT_GT(operations, 0) << path << " has no operation";
  }
}

// Each status of each operation says what its body is: a media type with a schema.
TEST(OpenApi, EveryResponseOfEveryOperationHasASchema) {
  for (const auto& [path, item] : document().at("paths").items()) {
    for (const auto& [method, op] : item.items()) {
      if (!kHttpMethods.count(method)) continue;
      const std::string where = upper(method) + " " + path;
      ASSERT_TRUE(op.contains("responses") && op["responses"].is_object()) << where;
      ASSERT_FALSE(op["responses"].empty()) << where;
      bool success = false;
      for (const auto& [status, response] : op["responses"].items()) {
        EXPECT_TRUE(std::regex_match(status, std::regex("[1-5][0-9][0-9]"))) << where << status;
        success = success || status.starts_with('2');
        const json& r = deref(response);
        ASSERT_TRUE(r.contains("description")) << where << " " << status;
        if (status == "304") continue;  // Not Modified has no body by definition (RFC 9110)
        ASSERT_TRUE(r.contains("content") && r["content"].is_object() && !r["content"].empty())
            << where << " " << status << " has no content";
        for (const auto& [media, content] : r["content"].items()) {
          EXPECT_TRUE(content.contains("schema") && content["schema"].is_object() &&
                      !content["schema"].empty())
              << where << " " << status << " " << media << " has no schema";
          if (status.front() != '2') {
            EXPECT_EQ(media, "application/json") << where << " " << status;
          }
        }
      }
      EXPECT_TRUE(success) << where << " has no 2xx response";
      // Every refusal the HTTP layer itself may give on any route.
      for (const char* status : {"400", "408", "413", "431", "500", "503"})
        EXPECT_TRUE(op["responses"].contains(status)) << where << " lacks " << status;
      const bool open = op.contains("security") && op["security"].empty();
      EXPECT_EQ(op["responses"].contains("401"), !open) << where << ": 401 iff it needs a token";
    }
  }
}

// The health probes and the dashboard's page are the routes without a token
// (api/server/auth.cpp), and only they: the page holds no data and asks for the token itself.
TEST(OpenApi, OnlyTheHealthProbesAndThePageAreOpen) {
  std::set<std::string> open;
  for (const auto& [path, item] : document().at("paths").items())
    for (const auto& [method, op] : item.items())
      if (kHttpMethods.count(method) && op.contains("security") && op["security"].empty())
        open.insert(path);
  EXPECT_EQ(open, (std::set<std::string>{"/", "/v1/health", "/v1/health/live"}));
  ASSERT_TRUE(document().contains("security"));
  EXPECT_TRUE(document()["components"]["securitySchemes"].contains("bearerToken"));
}

TEST(OpenApi, EveryTemplateParameterIsDeclared) {
  const std::regex param(R"(\{([^}]+)\})");
  for (const auto& [path, item] : document().at("paths").items()) {
    std::set<std::string> declared;
    const auto add = [&](const json& list) {
      for (const auto& p : list) {
        const json& d = deref(p);
        if (d.value("in", "") == "path") declared.insert(d.value("name", ""));
      }
    };
    if (item.contains("parameters")) add(item["parameters"]);
    for (const auto& [method, op] : item.items())
      if (kHttpMethods.count(method) && op.contains("parameters")) add(op["parameters"]);
    std::set<std::string> used;
    for (std::sregex_iterator it(path.begin(), path.end(), param), end; it != end; ++it)
      used.insert((*it)[1]);
    EXPECT_EQ(declared, used) << path;
  }
}

TEST(OpenApi, EveryRefResolves) {
  std::vector<std::string> bad;
  collect_refs(document(), "#", bad);
  EXPECT_TRUE(bad.empty()) << bad.size() << " unresolved, first " << bad.front();
}

// A described path with an undescribed method: 405 whose Allow lists the described methods.
TEST(OpenApi, AllowOfA405IsTheDescribedMethods) {
  boost::asio::io_context io;
  test::FakeBackend backend(io);
  http::Router router(backend);
  for (const auto& [path, item] : document().at("paths").items()) {
    std::string allow;
    for (const auto& [method, op] : item.items()) {
      if (!kHttpMethods.count(method)) continue;
      allow += (allow.empty() ? "" : ", ") + upper(method);
    }
    const std::string target = std::regex_replace(
        std::regex_replace(path, std::regex(R"(\{n\})"), "3"), std::regex(R"(\{[^}]+\})"), "x1");
    const auto r = router.route({"DELETE", target, ""});
    EXPECT_EQ(r.reply.status, 405) << target;
    ASSERT_EQ(r.headers.size(), 1u) << target;
    EXPECT_EQ(r.headers[0].first, "Allow");
    // The document lists methods in its own order; compare as sets.
    const auto methods = [](std::string s) {
      std::set<std::string> out;
      for (std::size_t at = 0; at <= s.size();) {
        const auto comma = s.find(", ", at);
        out.insert(s.substr(at, comma - at));
        if (comma == std::string::npos) break;
        at = comma + 2;
      }
      return out;
    };
    EXPECT_EQ(methods(r.headers[0].second), methods(allow)) << target;
  }
}

TEST(OpenApi, ServedAtV1OpenApiJson) {
  boost::asio::io_context io;
  test::FakeBackend backend(io);
  http::Router router(backend);
  const auto r = router.route({"GET", "/v1/openapi.json", ""});
  EXPECT_EQ(r.reply.status, 200);
  EXPECT_EQ(r.reply.content_type, "application/json");
  EXPECT_EQ(r.reply.body, api::openapi_json());
  EXPECT_EQ(json::parse(r.reply.body), document());
  EXPECT_TRUE(backend.calls().empty());
}

}  // namespace
}  // namespace calstand
