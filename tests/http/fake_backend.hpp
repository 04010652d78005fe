#pragma once
// FakeBackend: an ApiBackend for the HTTP tests that records every call (so a test can prove
// that a refused request reached nothing) and answers with replies the test sets. Event
// streams: subscribe_events sends the current state at once, like the real backend; the test
// then emits further events through emit(), which runs on the server's io_context.
// Calls arrive on the io_context thread and are read by the test thread: all under a mutex.

#include <boost/asio.hpp>
#include <condition_variable>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/server/api_backend.hpp"

namespace calstand::test {

using daemon::ApiReply;

class FakeBackend : public daemon::ApiBackend {
 public:
  explicit FakeBackend(boost::asio::io_context& io) : io_(io) {}

  // Reply for a call name ("health", "create_session", "abort", …); default 200 echo.
  void set_reply(const std::string& call, ApiReply reply) {
    std::lock_guard lock(m_);
    replies_[call] = std::move(reply);
  }
  void throw_on(const std::string& call) {
    std::lock_guard lock(m_);
    throwing_[call] = true;
  }
  std::vector<std::string> calls() const {
    std::lock_guard lock(m_);
    return calls_;
  }
  nlohmann::json last_body() const {
    std::lock_guard lock(m_);
    return last_body_;
  }

  ApiReply health() override { return answer("health", {{"status", "ok"}}); }
  ApiReply stand() override { return answer("stand", {{"table", {{"connected", true}}}}); }
  ApiReply create_session(const nlohmann::json& body) override {
    {
      std::lock_guard lock(m_);
      last_body_ = body;
    }
    return answer("create_session", {{"id", "s-0001"}}, 201);
  }
  ApiReply list_sessions() override { return answer("list_sessions", nlohmann::json::array()); }
  ApiReply get_session(const std::string& id) override {
    return answer("get_session " + id,
                  {{"id", id}, {"state", "moving"}, {"step", 1}, {"steps", 4}});
  }
  ApiReply session_action(const std::string& id, std::string_view action) override {
    return answer(std::string(action) + " " + id, {{"id", id}, {"action", action}});
  }
  ApiReply result(const std::string& id) override { return answer("result " + id, {{"id", id}}); }
  ApiReply positions_csv(const std::string& id) override {
    auto r = answer("positions_csv " + id, {});
    if (r.status == 200 && r.body == "null")
      r = ApiReply{200, "text/csv", "index,kind\n0,static\n"};
    return r;
  }
  ApiReply list_plans() override { return answer("list_plans", nlohmann::json::array()); }
  ApiReply get_plan(const std::string& name) override {
    return answer("get_plan " + name, {{"name", name}});
  }
  ApiReply samples_npy(const std::string& id, int index) override {
    return answer("samples_npy " + id + " " + std::to_string(index), {{"id", id}});
  }
  ApiReply metrics() override {
    auto r = answer("metrics", {});
    if (r.status == 200 && r.body == "null")
      r = ApiReply{200, "text/plain; version=0.0.4", "standd_up 1\n"};
    return r;
  }

  // Answers later, from the io_context, like standd's (the table thread does the work).
  void stand_reset(const std::string& who, ReplyHandler done) override {
    {
      std::lock_guard lock(m_);
      last_reset_by_ = who;
    }
    ApiReply r = answer("stand_reset", {{"cleared", nlohmann::json::array({"outer"})},
                                        {"still_faulted", nlohmann::json::array()}});
    boost::asio::post(io_, [r = std::move(r), done = std::move(done)] { done(r); });
  }
  std::string last_reset_by() const {
    std::lock_guard lock(m_);
    return last_reset_by_;
  }

  // Like the real backend: without `after_id` the current state first (id: the last event's),
  // with it the logged events after that id; emit() logs every event with the next id.
  std::shared_ptr<void> subscribe_events(const std::string& id,
                                         std::optional<std::uint64_t> after_id, EventSink sink,
                                         ApiReply& error) override {
    record("subscribe " + id + (after_id ? " after " + std::to_string(*after_id) : ""));
    if (id == "nope") {
      error = ApiReply::error(404, "no session nope");
      return nullptr;
    }
    std::vector<Logged> replay;
    {
      std::lock_guard lock(m_);
      auto& log = logs_[id];
      if (!after_id) {
        replay.push_back({log.size(), "state", {{"state", "moving"}, {"step", 0}}});
      } else {
        for (const auto& e : log)
          if (e.id > *after_id) replay.push_back(e);
      }
    }
    for (const auto& e : replay)
      if (!sink(e.id, e.event, e.data)) return nullptr;
    {
      std::lock_guard lock(m_);
      sinks_[id] = std::move(sink);
      ++subscribers_;
    }
    cv_.notify_all();
    return std::shared_ptr<void>(new int(0), [this](void* handle) {
      delete static_cast<int*>(handle);
      std::lock_guard lock(m_);
      --subscribers_;
      cv_.notify_all();
    });
  }

  // Waits (test thread) until `n` event subscriptions are open.
  bool wait_subscribers(int n, std::chrono::seconds limit = std::chrono::seconds(10)) {
    std::unique_lock lock(m_);
    return cv_.wait_for(lock, limit, [&] { return subscribers_ == n; });
  }

  // Sends one event to the subscriber of `id` on the io_context thread.
  void emit(const std::string& id, std::string event, nlohmann::json data) {
    boost::asio::post(io_, [this, id, event = std::move(event), data = std::move(data)] {
      EventSink sink;
      std::uint64_t event_id = 0;
      {
        std::lock_guard lock(m_);
        auto& log = logs_[id];
        event_id = log.size() + 1;
        log.push_back({event_id, event, data});
        const auto it = sinks_.find(id);
        if (it == sinks_.end()) return;
        sink = it->second;
      }
      if (!sink(event_id, event, data)) {
        std::lock_guard lock(m_);
        sinks_.erase(id);
      }
    });
  }

 private:
  std::string last_reset_by_;
  void record(const std::string& call) {
    std::lock_guard lock(m_);
    calls_.push_back(call);
  }
  ApiReply answer(const std::string& call, nlohmann::json fallback, int status = 200) {
    record(call);
    const std::string name = call.substr(0, call.find(' '));
    std::lock_guard lock(m_);
    if (throwing_.count(name)) throw std::runtime_error("fake failure in " + name);
    if (const auto it = replies_.find(name); it != replies_.end()) return it->second;
    return ApiReply::json(status, fallback);
  }

  boost::asio::io_context& io_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::string> calls_;
  std::map<std::string, ApiReply> replies_;
  std::map<std::string, bool> throwing_;
  struct Logged {
    std::uint64_t id;
    std::string event;
    nlohmann::json data;
  };
  std::map<std::string, EventSink> sinks_;
  std::map<std::string, std::vector<Logged>> logs_;
  nlohmann::json last_body_;
  int subscribers_ = 0;
};

}  // namespace calstand::test
