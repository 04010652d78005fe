#pragma once
// Free space in the state directory, for the 507 of POST /v1/sessions: a session that starts
// on a nearly full disk fails at its first step and leaves a half-written directory, so standd
// refuses to start one while the free space is below [daemon] min_free_mb (default 100).
// "Free" is what an unprivileged writer may use (statvfs f_bavail), which is what standd is.

#include <cstdint>
#include <optional>
#include <string>

#include "common/result.hpp"

namespace calstand::daemon {

// Bytes available to standd in the file system holding `dir`.
Result<std::uint64_t> free_bytes(const std::string& dir);

// Why a new session may not start ("state_dir /var/lib/standd has 12 MB free, below
// min_free_mb = 100"), or nullopt when there is room (or min_free_mb is 0). An unreadable
// file system counts as full: standd could not store the session anyway.
std::optional<std::string> low_space(const std::string& state_dir, std::int64_t min_free_mb);

}  // namespace calstand::daemon
