#include "session/session_state.hpp"

#include <array>

namespace calstand::daemon {

namespace {
// kAllSessionStates lists the enum in order, so a state's index is its position.
static_assert(static_cast<size_t>(kAllSessionStates.back()) == kAllSessionStates.size() - 1);
constexpr std::array<std::string_view, kAllSessionStates.size()> kNames = {
    "queued",  "homing", "moving", "settling", "acquiring",  "waiting",
    "solving", "done",   "failed", "aborted",  "interrupted"};
}  // namespace

std::string_view to_string(SessionState s) { return kNames.at(static_cast<size_t>(s)); }

std::optional<SessionState> session_state_from_string(std::string_view s) {
  for (size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == s) return kAllSessionStates[i];
  return std::nullopt;
}

bool is_terminal(SessionState s) {
  return s == SessionState::done || s == SessionState::failed || s == SessionState::aborted ||
         s == SessionState::interrupted;
}

}  // namespace calstand::daemon
