#include "tools/standctl/session_follow.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "common/safe_text.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/sanitize.hpp"

namespace calstand::standctl {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// Three keepalive intervals (15 s each) and a little: a stream this silent is dead.
constexpr auto kIdleTimeout = std::chrono::seconds(50);
// Reconnecting gives up after this long without the daemon answering.
constexpr auto kGiveUpAfter = std::chrono::seconds(60);

volatile std::sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

// SIGINT sets a flag that the stream's poll sees (no SA_RESTART: a blocked call returns).
class SigintFlag {
 public:
  SigintFlag() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_);
  }
  ~SigintFlag() { ::sigaction(SIGINT, &old_, nullptr); }
  SigintFlag(const SigintFlag&) = delete;
  SigintFlag& operator=(const SigintFlag&) = delete;
  static bool raised() { return g_interrupted != 0; }

 private:
  struct sigaction old_ {};
};

// "standctl" as this invocation would need to be typed again (its --api when not the default).
std::string standctl_prefix(const Ctx& c) {
  const char* env = std::getenv("STANDD_API");
  const std::string fallback = env && *env ? env : "unix:/run/standd/api.sock";
  return c.o.api == fallback ? "standctl" : "standctl --api " + c.o.api;
}

class Follower {
 public:
  Follower(Ctx& c, std::string id)
      : c_(c), id_(std::move(id)), ask_(c.tty && !c.o.json && ::isatty(STDIN_FILENO) == 1) {}

  int run();

 private:
  bool on_event(const http::SseEvent& e);
  void show_progress(const std::string& event, const json& data);
  void show_prompt(const Progress& p);
  bool poll();  // the stream's turn to look at Ctrl-C and stdin; true: stop
  void read_stdin();
  void confirm();
  bool back_off(int attempt);
  int detach();
  void end_line() {
    if (c_.tty && drew_ && !c_.o.json) c_.out << "\n" << std::flush;
    drew_ = false;
  }

  Ctx& c_;
  std::string id_;
  bool ask_;  // a terminal on stdin and stdout: Enter confirms a prompt
  std::string last_line_;
  LiveLinePrinter live_lines_;  // a live line only when it changed
  std::string shown_prompt_;    // "step:prompt" of the prompt on screen ("" none)
  bool waiting_ = false;        // the session waits for a confirm
  bool drew_ = false;
  bool ended_ = false;
  std::size_t events_ = 0;
  json last_;
};

bool Follower::on_event(const http::SseEvent& e) {
  ++events_;
  const json data = safe_for(c_, json::parse(e.data, nullptr, false));
  if (c_.o.json) {
    json line{{"event", e.event}, {"data", data}};
    if (!e.id.empty()) line["id"] = e.id;
    c_.out << terminal_safe_dump(line) << "\n" << std::flush;
  } else {
    show_progress(e.event, data);
  }
  if (data.is_object()) {
    last_ = data;
    waiting_ = data.value("state", "") == "waiting";
  }
  ended_ = e.event == http::kSseEndEvent;
  return !ended_;
}

void Follower::show_progress(const std::string& event, const json& data) {
  const Progress p = progress_from_json(data);
  const std::string line = c_.tty ? progress_bar(p) : progress_line(id_, p);
  if (event == "step" && data.is_object() && data.contains("live")) {
    // The live estimate's lines that changed with this step, above the bar on a terminal.
    if (const std::string lines = live_lines_.changed(data["live"]); !lines.empty()) {
      std::istringstream in(lines);
      for (std::string l; std::getline(in, l);) {
        if (c_.tty)
          c_.out << "\r\x1b[K" << l << "\n";
        else
          c_.out << "session " << id_ << ": " << l << "\n";
      }
      last_line_.clear();
    }
  }
  if (line != last_line_) {
    if (c_.tty)
      c_.out << "\r\x1b[K" << line << std::flush;
    else
      c_.out << line << "\n" << std::flush;
    drew_ = true;
    last_line_ = line;
  }
  show_prompt(p);
}

// A prompt step: its text at once, with how to confirm; once per step.
void Follower::show_prompt(const Progress& p) {
  if (p.state != "waiting" || p.prompt.empty()) {
    shown_prompt_.clear();
    return;
  }
  const std::string key = std::to_string(p.step) + ":" + p.prompt;
  if (key == shown_prompt_) return;
  shown_prompt_ = key;
  c_.out << (c_.tty ? "\n" : "") << "operator: " << p.prompt << "\n";
  if (ask_)
    c_.out << "  press Enter to confirm (or run: " << standctl_prefix(c_) << " confirm " << id_
           << ")\n";
  else
    c_.out << "  when done, confirm with: " << standctl_prefix(c_) << " confirm " << id_ << "\n";
  c_.out << std::flush;
  last_line_.clear();
  drew_ = false;
}

bool Follower::poll() {
  if (SigintFlag::raised()) return true;
  if (ask_) read_stdin();
  return SigintFlag::raised();
}

// What the operator typed (a line, in the terminal's canonical mode): Enter confirms when the
// session waits; other times it is ignored. End of input stops asking.
void Follower::read_stdin() {
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0 || (p.revents & (POLLIN | POLLHUP)) == 0) return;
  char buf[256];
  const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
  if (n <= 0) {
    ask_ = false;
    return;
  }
  if (std::string_view(buf, static_cast<std::size_t>(n)).find('\n') == std::string_view::npos)
    return;
  if (waiting_ && !shown_prompt_.empty()) confirm();
}

void Follower::confirm() {
  const auto r = c_.client->request("POST", "/v1/sessions/" + id_ + "/confirm");
  if (!r) {
    c_.err << "standctl: confirm: " << terminal_safe(r.error().message) << "\n" << std::flush;
  } else if (r->status >= 400) {
    c_.err << "standctl: confirm: " << terminal_safe(error_text(*r)) << "\n" << std::flush;
  } else {
    c_.out << "confirmed\n" << std::flush;
    waiting_ = false;
  }
}

// Waits before reconnect attempt `attempt` (0.5 s, 1 s, 2 s, then 4 s); false on Ctrl-C.
bool Follower::back_off(int attempt) {
  const auto wait = std::chrono::milliseconds(500 << std::min(attempt, 3));
  const auto until = Clock::now() + wait;
  while (Clock::now() < until) {
    if (poll()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

int Follower::detach() {
  end_line();
  const std::string prefix = standctl_prefix(c_);
  c_.err << "\nstandctl: detached; session " << id_ << " goes on.\n"
         << "  watch it again: " << prefix << " watch " << id_ << "\n"
         << "  abort it:       " << prefix << " abort " << id_ << "\n"
         << std::flush;
  return kExitDetached;
}

int Follower::run() {
  const SigintFlag sigint;
  const std::string target = "/v1/sessions/" + id_ + "/events";
  std::string last_id;
  int attempt = 0;
  auto answered = Clock::now();  // the daemon last streamed to us
  while (true) {
    const std::size_t before = events_;
    auto r = c_.client->stream_events(
        target, [this](const http::SseEvent& e) { return on_event(e); }, kIdleTimeout, last_id,
        [this] { return poll(); });
    if (SigintFlag::raised() || (r && r->end == ApiClient::StreamEnd::interrupted)) return detach();
    if (r) last_id = r->last_event_id;
    if (ended_) break;
    if (r && r->end == ApiClient::StreamEnd::replied) {
      end_line();
      return fail(c_, "GET " + target + ": " + error_text(r->response));
    }
    // A stream that had begun (however long ago) counts as the daemon answering until now: the
    // minute of reconnecting starts when it is lost, not when it was opened.
    if (r) answered = Clock::now();
    const std::string why = !r ? r.error().message
                            : r->end == ApiClient::StreamEnd::lost
                                ? r->error
                                : "the daemon closed the event stream";
    if (events_ > before) attempt = 0;
    if (Clock::now() - answered > kGiveUpAfter) {
      end_line();
      return fail(c_, why + "; gave up reconnecting after 60 s");
    }
    end_line();
    last_line_.clear();
    c_.err << "standctl: " << terminal_safe(why) << "; reconnecting\n" << std::flush;
    if (!back_off(attempt++)) return detach();
  }
  end_line();
  // The final view, as the daemon now has it.
  int code = 0;
  const auto s = call(c_, "GET", "/v1/sessions/" + id_, code);
  if (!s) return code;
  if (const json j = parse_body(c_, *s); j.is_object()) last_ = j;
  return report_end(c_, id_, last_);
}

}  // namespace

int session_exit_code(const json& view) {
  const std::string state = view.is_object() ? view.value("state", "") : "";
  if (state == "done") {
    const auto it = view.find("outcome");
    const bool pass = it == view.end() || !it->is_string() || it->get<std::string>() == "pass";
    return pass ? kExitDone : kExitOutcomeFail;
  }
  if (state == "failed") return kExitFailed;
  if (state == "aborted") return kExitAborted;
  if (state == "interrupted") return kExitInterrupted;
  return kExitError;
}

int report_end(Ctx& c, const std::string& id, const json& view) {
  const std::string state = view.is_object() ? view.value("state", "") : "";
  const std::string outcome =
      view.is_object() && view.contains("outcome") && view["outcome"].is_string()
          ? view["outcome"].get<std::string>()
          : "";
  if (c.o.json)
    c.out << terminal_safe_dump(view) << "\n";
  else
    c.out << "session " << id << " " << state << (outcome.empty() ? "" : " (" + outcome + ")")
          << "\n";
  c.out << std::flush;
  const int code = session_exit_code(view);
  const std::string error = view.is_object() ? view.value("error", "") : "";
  if (code == kExitOutcomeFail) {
    (void)fail(c, "session " + id + " outcome " + outcome);
  } else if (code != kExitDone) {
    (void)fail(c, "session " + id + " ended " + state + (error.empty() ? "" : ": " + error));
  }
  return code;
}

int follow_session(Ctx& c, const std::string& id) { return Follower(c, id).run(); }

}  // namespace calstand::standctl
