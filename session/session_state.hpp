#pragma once
// The states of a calibration session (docs/api.md) and what may follow what.
//   queued → homing → (moving → settling → acquiring | waiting → settling → acquiring)* →
//   solving → done; any non-terminal state → failed | aborted | interrupted.
// interrupted (daemon stopped or crashed mid-session) is the one terminal-looking state that
// can be left again: resume → queued.

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace calstand::daemon {

enum class SessionState {
  queued,
  homing,
  moving,
  settling,
  acquiring,
  waiting,
  solving,
  done,
  failed,
  aborted,
  interrupted
};

// Every state in declaration order, for whoever must list them all (metrics, docs).
inline constexpr std::array<SessionState, 11> kAllSessionStates = {
    SessionState::queued,   SessionState::homing,     SessionState::moving,
    SessionState::settling, SessionState::acquiring,  SessionState::waiting,
    SessionState::solving,  SessionState::done,       SessionState::failed,
    SessionState::aborted,  SessionState::interrupted};

std::string_view to_string(SessionState s);
std::optional<SessionState> session_state_from_string(std::string_view s);
// done, failed, aborted, interrupted: no thread works on the session.
bool is_terminal(SessionState s);

}  // namespace calstand::daemon
