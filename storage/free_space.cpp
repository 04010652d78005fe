#include "storage/free_space.hpp"

#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>

namespace calstand::daemon {

Result<std::uint64_t> free_bytes(const std::string& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0)
    return Error{"statvfs " + dir + ": " + std::strerror(errno)};
  return static_cast<std::uint64_t>(st.f_bavail) * st.f_frsize;
}

std::optional<std::string> low_space(const std::string& state_dir, std::int64_t min_free_mb) {
  if (min_free_mb <= 0) return std::nullopt;
  const auto free = free_bytes(state_dir);
  if (!free) return "state_dir: " + free.error().message;
  constexpr std::uint64_t kMiB = 1024 * 1024;
  if (*free >= static_cast<std::uint64_t>(min_free_mb) * kMiB) return std::nullopt;
  return "state_dir " + state_dir + " has " + std::to_string(*free / kMiB) +
         " MB free, below min_free_mb = " + std::to_string(min_free_mb);
}

}  // namespace calstand::daemon
