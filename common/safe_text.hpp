#pragma once
// Text from a peer made safe to store and to print on a terminal. A label, a prompt or an error
// message may carry control characters — ESC sequences that move the cursor, clear the screen
// or set the window title, C1 controls (U+0080..U+009F, U+009B is a one-byte CSI), BEL — or
// bytes that are not UTF-8. standd refuses such text where a client sends it (dut, label);
// standctl replaces it in everything it prints from the daemon.
//
// "Unprintable" here: C0 controls (U+0000..U+001F, tab and newline included), DEL (U+007F),
// C1 controls, and any byte that is not part of well-formed UTF-8. Everything else (accents,
// CJK, symbols) is kept.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace calstand {

// Byte offset of the first unprintable character (or malformed UTF-8), nullopt when none.
std::optional<std::size_t> first_unprintable(std::string_view text);

// `text` with every unprintable character and every malformed byte replaced by '?'.
std::string terminal_safe(std::string_view text);

}  // namespace calstand
