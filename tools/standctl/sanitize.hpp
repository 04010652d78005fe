#pragma once
// Everything standctl prints from the daemon passes through here, so that a label, a prompt or
// an error message holding terminal escape sequences (clear the screen, move the cursor, set
// the window title) is shown as text and never acted on by the operator's terminal.
//   - tables and messages: every string of the reply with its control characters (C0, DEL,
//     C1) and malformed UTF-8 replaced by '?' (common/safe_text.hpp);
//   - --json: the daemon's data unchanged, written so that no control character reaches the
//     terminal raw: JSON escapes C0 itself, and C1 characters are written as \u0080..\u009f
//     (the same string to any JSON reader).

#include <nlohmann/json.hpp>
#include <string>

namespace calstand::standctl {

// A copy of `j` with every string (values and keys) made terminal-safe.
nlohmann::json terminal_safe_json(const nlohmann::json& j);

// j.dump(indent) with C1 control characters escaped; malformed UTF-8 replaced.
std::string terminal_safe_dump(const nlohmann::json& j, int indent = -1);

}  // namespace calstand::standctl
