#include "common/token_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace calstand {

namespace {

constexpr std::size_t kMaxTokenFileBytes = 64 * 1024;  // a token is a line, not a document

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string mode_text(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

// Why `mode` exposes the secret, or nullopt when it does not.
std::optional<std::string> loose_mode(const std::string& path, mode_t mode) {
  std::string problem;
  if (mode & S_IRWXO) {
    problem = "other users have access to it";
  } else if (mode & S_IWGRP) {
    problem = "its group can change it";
  } else {
    return std::nullopt;
  }
  return "token file " + path + " has mode " + mode_text(mode) + ": " + problem + " (chmod 0640 " +
         path + ")";
}

}  // namespace

Result<std::string> token_from_text(const std::string& text, const std::string& path) {
  std::size_t begin = 0;
  std::size_t end = text.size();
  while (begin < end && is_space(text[begin])) ++begin;
  while (end > begin && is_space(text[end - 1])) --end;
  if (begin == end) return Error{"token file " + path + " is empty"};
  for (std::size_t i = begin; i < end; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x21 || c > 0x7E) {
      return Error{
          "token file " + path + ": the token contains " +
          (is_space(text[i]) ? std::string("whitespace") : std::string("a non-printable byte")) +
          " at byte " + std::to_string(i + 1) + " (only its ends are trimmed)"};
    }
  }
  return text.substr(begin, end - begin);
}

Result<TokenFile> read_token_file(const std::string& path, bool strict) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    return Error{"cannot read token file " + path + ": " + std::strerror(errno)};
  }
  // The mode of the file actually opened (fstat), not of whatever the path names later.
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{"token file " + path + " is not a regular file"};
  }
  TokenFile out;
  if (auto loose = loose_mode(path, st.st_mode)) {
    if (strict) {
      ::close(fd);
      return Error{*loose};
    }
    out.warning = loose;
  }
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return Error{"cannot read token file " + path + ": " + std::strerror(e)};
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxTokenFileBytes) {
      ::close(fd);
      return Error{"token file " + path + " is larger than 64 KiB; it should hold one token"};
    }
  }
  ::close(fd);
  auto token = token_from_text(text, path);
  if (!token) return token.error();
  out.token = std::move(*token);
  return out;
}

}  // namespace calstand
