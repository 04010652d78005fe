// libFuzzer: arbitrary bytes as what a client sends standd's API — Beast's request parser
// (with the server's header and body limits, fed in fuzzer-chosen pieces, pipelined requests
// one after the other), bearer authentication, the Router and the JSON body checks — against a
// backend that touches no hardware. Invariants (abort on violation):
//   - nothing but the parser's error codes comes out: no exception, no crash;
//   - every reply has a status in 100..599, and every 4xx/5xx body is a JSON object with an
//     "error" string (so it can be dumped and parsed again: valid UTF-8);
//   - a request without the token reaches the backend only on /v1/health;
//   - what reaches create_session is what the router promises: an object with a "plan" name or
//     object, "dut"/"label" strings of at most 256 printable bytes, and no key seen twice.
#include <spdlog/spdlog.h>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http.hpp>
#include <cstdlib>
#include <string>

#include "api/server/auth.hpp"
#include "api/server/json_body.hpp"
#include "api/server/router.hpp"
#include "common/safe_text.hpp"

namespace bhttp = boost::beast::http;
using calstand::daemon::ApiReply;
using nlohmann::json;

namespace {

constexpr std::string_view kToken = "fuzz-token";

void check_text(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end()) return;
  if (!it->is_string()) std::abort();
  const auto& s = it->get_ref<const std::string&>();
  if (s.size() > calstand::http::kMaxTextFieldBytes || calstand::first_unprintable(s)) std::abort();
}

class FuzzBackend : public calstand::daemon::ApiBackend {
 public:
  bool authorized = false;  // set per request by the harness
  std::string path;

  ApiReply health() override { return ok(); }
  ApiReply stand() override { return guarded_ok(); }
  ApiReply create_session(const json& body) override {
    if (!authorized) std::abort();
    if (!body.is_object() || !body.contains("plan")) std::abort();
    const json& plan = body["plan"];
    if (!(plan.is_object() || (plan.is_string() && !plan.get_ref<const std::string&>().empty())))
      std::abort();
    check_text(body, "dut");
    check_text(body, "label");
    return ApiReply::json(201, {{"id", "s-1"}, {"keys", body.size()}});
  }
  ApiReply list_sessions() override { return guarded_ok(); }
  ApiReply get_session(const std::string& id) override { return id_reply(id); }
  ApiReply session_action(const std::string& id, std::string_view) override { return id_reply(id); }
  ApiReply result(const std::string& id) override { return id_reply(id); }
  ApiReply positions_csv(const std::string& id) override { return id_reply(id); }
  ApiReply samples_npy(const std::string& id, int index) override {
    if (index < 0) std::abort();
    return id_reply(id);
  }
  ApiReply metrics() override { return guarded_ok(); }
  std::shared_ptr<void> subscribe_events(const std::string&, std::optional<std::uint64_t>,
                                         EventSink, ApiReply& error) override {
    error = ApiReply::error(404, "no events here");
    return nullptr;
  }

 private:
  ApiReply ok() { return ApiReply::json(200, {{"status", "ok"}}); }
  ApiReply guarded_ok() {
    if (!authorized) std::abort();
    return ok();
  }
  ApiReply id_reply(const std::string& id) {
    if (!authorized || !calstand::http::valid_session_id(id)) std::abort();
    return ApiReply::json(200, {{"id", id}});
  }
};

void check_reply(const calstand::http::RouteResult& r) {
  if (r.events_for) return;
  if (r.reply.status < 100 || r.reply.status > 599) std::abort();
  if (r.reply.status < 400) return;
  const json j = json::parse(r.reply.body, nullptr, false);
  if (!j.is_object() || !j.contains("error") || !j["error"].is_string()) std::abort();
}

// One request as standd's Connection handles it: auth, then the router.
void serve(calstand::http::Router& router, FuzzBackend& backend,
           const calstand::http::BearerAuth& auth, bhttp::request<bhttp::string_body>& req) {
  const std::string_view target = req.target();
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  backend.authorized = auth.allows(path, req[bhttp::field::authorization]);
  if (!backend.authorized && path != "/v1/health") return;  // 401, no route
  check_reply(router.route({req.method_string(), target, req.body()}));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // The first byte picks the size of the pieces the socket delivers (1..256 bytes).
  const std::size_t piece = std::size_t{data[0]} + 1;
  const char* bytes = reinterpret_cast<const char*>(data + 1);
  std::size_t left = size - 1;
  FuzzBackend backend;
  calstand::http::Router router(backend);
  const calstand::http::BearerAuth auth{std::string(kToken)};
  for (int requests = 0; requests < 8 && left > 0; ++requests) {
    bhttp::request_parser<bhttp::string_body> parser;
    parser.header_limit(16 * 1024);
    parser.body_limit(1024 * 1024);
    parser.eager(true);  // as http::async_read, which standd uses
    boost::beast::error_code ec;
    std::string pending;  // what the parser has not consumed yet, as Beast's flat_buffer holds
    while (!parser.is_done() && (left > 0 || !pending.empty())) {
      const std::size_t n = std::min(piece, left);
      pending.append(bytes, n);
      bytes += n;
      left -= n;
      const std::size_t used = parser.put(boost::asio::buffer(pending), ec);
      pending.erase(0, used);
      if (!ec && used == 0 && n == 0) break;  // no progress possible
      if (ec == bhttp::error::need_more) {
        ec = {};
        if (left == 0) break;
        continue;
      }
      if (ec) break;
    }
    if (!ec && !parser.is_done() && left == 0) parser.put_eof(ec);
    if (ec || !parser.is_done()) return 0;  // standd answers 4xx and closes
    auto req = parser.release();
    serve(router, backend, auth, req);
    // Unconsumed bytes are the next pipelined request.
    if (!pending.empty()) {
      static thread_local std::string carry;
      carry = pending + std::string(bytes, left);
      bytes = carry.data();
      left = carry.size();
    }
  }
  return 0;
}
