#pragma once
// A lexical pass over TOML text before toml++ parses it, for the one class of input that
// toml++ 3.3.0 (Debian 12) mishandles: a non-ASCII character where its parser asks "is this
// whitespace?" — in a key (bare or quoted), outside any string, or right after a backslash in
// a multi-line basic string — reaches a `__builtin_unreachable()` in
// is_non_ascii_horizontal_whitespace() for most code points (undefined behaviour; found by
// fuzz/fuzz_plan_config, upstream marzer/tomlplusplus#295, fixed after 3.3.0).
//
// Every such position is an error in TOML anyway (keys and syntax are ASCII; escapes are
// ASCII), except one: a line-ending backslash in a multi-line basic string whose next line
// starts with a non-ASCII character. That one is refused too, with a message that says how to
// write it (escape the character, or keep it on the backslash's line).
// Non-ASCII text in string values and comments is untouched.

#include <optional>
#include <string>
#include <string_view>

#include "common/located_error.hpp"

namespace calstand::config {

// The first such position as "SOURCE:LINE: TOML syntax: …", nullopt when there is none.
std::optional<LocatedError> toml_unicode_hazard(std::string_view text,
                                                const std::string& source_name);

}  // namespace calstand::config
