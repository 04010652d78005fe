#include "config/toml_prescan.hpp"

#include <vector>

namespace calstand::config {

namespace {

bool non_ascii(char c) { return static_cast<unsigned char>(c) >= 0x80; }
bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
// What toml++ skips after a line-ending backslash (it counts \v and \f as line ends there).
bool line_space(char c) { return blank(c) || c == '\n' || c == '\v' || c == '\f'; }

// Follows TOML's structure as far as the hazard needs: comments, the four string forms, and
// whether the parser is reading a key (statement start, table headers, inline tables after
// '{' and ',') or a value (after '=', inside arrays).
class Prescan {
 public:
  Prescan(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  std::optional<LocatedError> run() {
    while (i_ < t_.size() && !error_) step();
    return error_;
  }

 private:
  void step() {
    const char c = t_[i_];
    if (c == '\n') {
      ++line_;
      if (stack_.empty()) key_ = true;  // a new statement
      ++i_;
    } else if (c == '#') {
      while (i_ < t_.size() && t_[i_] != '\n') ++i_;
    } else if ((c == '"' || c == '\'') && (key_ || value_start_)) {
      string(c);
      value_start_ = false;
    } else if (non_ascii(c)) {
      fail(key_ ? "a key must be ASCII (a non-ASCII character outside quotes)"
                : "a non-ASCII character outside a string or a comment");
    } else {
      structure(c);
      ++i_;
    }
  }

  void structure(char c) {
    if (key_) {
      if (c == '=') {
        key_ = false;
        value_start_ = true;
      }
      if (c == '}' && !stack_.empty()) close();  // {} (an empty inline table)
      return;
    }
    if (blank(c)) return;  // a value may still start
    value_start_ = false;
    if (c == '[') {
      stack_.push_back('[');
      value_start_ = true;
    } else if (c == '{') {
      stack_.push_back('{');
      key_ = true;
    } else if (c == ',') {
      key_ = !stack_.empty() && stack_.back() == '{';
      value_start_ = !key_;
    } else if (c == ']' || c == '}') {
      close();
    }
  }

  void close() {
    if (!stack_.empty()) stack_.pop_back();
    key_ = false;  // what follows a closed array or table is a separator of its container
  }

  void string(char quote) {
    const std::string_view triple = quote == '"' ? "\"\"\"" : "'''";
    const bool multi = t_.substr(i_, 3) == triple;
    const bool basic = quote == '"';
    i_ += multi ? 3 : 1;
    while (i_ < t_.size() && !error_) {
      const char c = t_[i_];
      if (c == '\n') {
        if (!multi) return;  // unterminated: toml++ reports it
        ++line_;
      } else if (c == quote && (!multi || t_.substr(i_, 3) == triple)) {
        i_ += multi ? 3 : 1;
        while (multi && i_ < t_.size() && t_[i_] == quote) ++i_;  // """" ends with a quote in it
        return;
      } else if (basic && c == '\\') {
        escape(multi);
        continue;
      } else if (key_ && non_ascii(c)) {
        return fail("a key must be ASCII (a non-ASCII character in a quoted key)");
      }
      ++i_;
    }
  }

  // At a backslash inside a basic string.
  void escape(bool multi) {
    ++i_;
    if (i_ >= t_.size()) return;
    const char c = t_[i_];
    if (non_ascii(c)) return fail("an escape must be ASCII (\\ before a non-ASCII character)");
    if (!multi || !line_space(c)) {
      if (c != '\n') ++i_;  // an ordinary escape: the escaped character is skipped
      return;
    }
    // Whitespace after a backslash of a multi-line string: toml++ skips the blanks, asking of
    // the first other character whether it is whitespace too.
    std::size_t j = i_;
    while (j < t_.size() && (t_[j] == ' ' || t_[j] == '\t')) ++j;
    if (j < t_.size() && non_ascii(t_[j])) {
      i_ = j;
      return fail(
          "a backslash followed by blanks must end its line (here a non-ASCII character follows)");
    }
    // A line-ending backslash: everything up to the next non-whitespace is trimmed.
    while (j < t_.size() && line_space(t_[j])) {
      if (t_[j] == '\n') ++line_;
      ++j;
    }
    i_ = j;
    if (i_ < t_.size() && non_ascii(t_[i_]))
      fail(
          "after a line-ending backslash the next line must not start with a non-ASCII "
          "character (write it as \\uXXXX, or keep it on the backslash's line)");
  }

  void fail(const std::string& what) {
    error_ = LocatedError(source_, line_, "", "TOML syntax: " + what);
  }

  std::string_view t_;
  const std::string& source_;
  std::size_t i_ = 0;
  int line_ = 1;
  bool key_ = true;
  // In a value: nothing but blanks since '=', '[' or ','. Only there does a quote open a
  // string; inside a bare token (135t'10…) it is just a character toml++ reads as part of it.
  bool value_start_ = false;
  std::vector<char> stack_;  // open '[' (arrays of a value) and '{' (inline tables)
  std::optional<LocatedError> error_;
};

}  // namespace

std::optional<LocatedError> toml_unicode_hazard(std::string_view text,
                                                const std::string& source_name) {
  return Prescan(text, source_name).run();
}

}  // namespace calstand::config
