#pragma once
// The one exception type for bad input: a config line, a plan key, a CSV cell, an HTTP body.
// It carries where the problem is so that every tool can print `FILE:LINE: key: what is wrong`
// (README.md, docs/configuration.md). Programs turn it into exit code 1; the daemon into a 400/422
// reply.

#include <stdexcept>
#include <string>

namespace calstand {

class LocatedError : public std::runtime_error {
 public:
  LocatedError(std::string file, int line, std::string key, std::string what)
      : std::runtime_error(format(file, line, key, what)),
        file_(std::move(file)),
        line_(line),
        key_(std::move(key)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 0 when the input has no lines (an HTTP body, say)
  const std::string& key() const { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& what) {
    std::string out = file;
    if (line > 0) out += ":" + std::to_string(line);
    if (!out.empty()) out += ": ";
    if (!key.empty()) out += key + ": ";
    return out + what;
  }
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace calstand
