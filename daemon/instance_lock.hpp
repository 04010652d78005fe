#pragma once
// One standd per stand: an exclusive flock(2) on state_dir/standd.lock, held for the daemon's
// life (the kernel drops it when the process dies, kill -9 included, so a stale file never
// blocks a restart). The holder writes its pid into the file, so that the one refused can say
// who holds the stand. `standd --probe` takes the same lock for its few seconds: it refuses
// while a daemon runs (it would take the serial line from under a session) and a daemon that
// starts meanwhile waits for nothing, it is refused and says so.

#include <optional>
#include <string>

#include "common/result.hpp"

namespace calstand::daemon {

class InstanceLock {
 public:
  // Takes the lock or fails at once: "… is held by standd pid N (…)". The directory must
  // exist; the file is created (0644) if it does not.
  static Result<InstanceLock> acquire(const std::string& state_dir, const std::string& role);
  // The pid a running holder wrote, if the lock is held by someone (nullopt: free or no file).
  static std::optional<long> holder(const std::string& state_dir);

  InstanceLock(InstanceLock&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) {
    other.fd_ = -1;
  }
  InstanceLock& operator=(InstanceLock&&) = delete;
  InstanceLock(const InstanceLock&) = delete;
  ~InstanceLock();

  const std::string& path() const { return path_; }

 private:
  InstanceLock(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

}  // namespace calstand::daemon
