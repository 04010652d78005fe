#pragma once
// The bearer token file, read the same way by standd (the secret it checks) and standctl (the
// secret it sends), so that a file one accepts always works for the other.
//
// The token is the file's content with all leading and trailing whitespace removed (blanks,
// tabs, CR, LF, VT, FF: an editor's indent or `echo`'s newline must not turn into a permanent
// 401). What remains must be non-empty visible ASCII (0x21..0x7E) — what an HTTP header carries
// unchanged; whitespace or control bytes inside it are an error, not a silent mismatch.
//
// Modes: a token file that others may read or that the group may write is a leaked or
// replaceable secret. `strict` (standd) refuses it; otherwise (standctl) the problem comes
// back as a warning and the token is used. Group read is fine: the documented install is
// root:standd 0640 so that the service user reads it through its group.

#include <optional>
#include <string>

#include "common/result.hpp"

namespace calstand {

struct TokenFile {
  std::string token;
  std::optional<std::string> warning;  // loose mode, when not strict
};

// The token of the file at `path`, or why it cannot be used (message names the file).
Result<TokenFile> read_token_file(const std::string& path, bool strict);

// The token within `text` (trimmed, checked), or why there is none. `path` names the source.
Result<std::string> token_from_text(const std::string& text, const std::string& path);

}  // namespace calstand
