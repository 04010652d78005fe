#pragma once
// Following one session live, for `standctl calibrate --wait` and `standctl watch`: every event
// of GET …/events shown as it arrives (a progress bar on a terminal, a line per change
// otherwise), a prompt step shown at once with how to confirm it — on a terminal, Enter
// confirms — and the stream re-opened on its own (with Last-Event-ID, so nothing is missed or
// repeated) when it drops or falls silent. Ctrl-C detaches: the session goes on. The exit
// code says how the session ended (docs/operations.md, "Exit codes of standctl").

#include <nlohmann/json.hpp>
#include <string>

#include "tools/standctl/command_context.hpp"

namespace calstand::standctl {

inline constexpr int kExitDone = 0;         // done, outcome pass (or none)
inline constexpr int kExitError = 1;        // standctl could not do it (daemon, connection)
inline constexpr int kExitUsage = 2;        // bad command line
inline constexpr int kExitOutcomeFail = 3;  // done, but an outcome other than pass
inline constexpr int kExitFailed = 4;       // the session failed
inline constexpr int kExitAborted = 5;      // the session was aborted
inline constexpr int kExitInterrupted = 6;  // the daemon stopped during the session
inline constexpr int kExitDetached = 130;   // Ctrl-C: standctl left, the session goes on

// The exit code for a session view whose state is terminal (kExitError for any other).
int session_exit_code(const nlohmann::json& view);

// Prints how the session ended (its state and outcome; the error on stderr) and returns its
// exit code.
int report_end(Ctx& c, const std::string& id, const nlohmann::json& view);

// Follows session `id` until it ends; returns report_end's code, kExitDetached on Ctrl-C,
// kExitError when the daemon cannot be reached for a minute or refuses the stream.
int follow_session(Ctx& c, const std::string& id);

}  // namespace calstand::standctl
