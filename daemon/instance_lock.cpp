#include "daemon/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace calstand::daemon {

namespace {

std::string lock_path(const std::string& state_dir) { return state_dir + "/standd.lock"; }

// What the holder wrote: "PID ROLE\n".
std::string read_holder(int fd) {
  char buf[128] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return "";
  std::string s(buf, static_cast<size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

Result<InstanceLock> InstanceLock::acquire(const std::string& state_dir, const std::string& role) {
  const std::string path = lock_path(state_dir);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Error{path + ": " + std::strerror(errno)};
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string who = read_holder(fd);
    ::close(fd);
    if (err == EWOULDBLOCK) {
      const auto space = who.find(' ');
      const std::string pid = who.substr(0, space);
      const std::string what = space == std::string::npos ? "standd" : who.substr(space + 1);
      return Error{path + " is held by " + (pid.empty() ? "another standd" : what + " pid " + pid) +
                   ": one standd per stand (stop it first, or use its API)"};
    }
    return Error{path + ": flock: " + std::strerror(err)};
  }
  const std::string me = std::to_string(::getpid()) + " " + role + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    return Error{path + ": cannot write the pid: " + err};
  }
  return InstanceLock(fd, path);
}

std::optional<long> InstanceLock::holder(const std::string& state_dir) {
  const int fd = ::open(lock_path(state_dir).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<long> out;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    const std::string who = read_holder(fd);
    out = std::strtol(who.c_str(), nullptr, 10);
  } else {
    ::flock(fd, LOCK_UN);
  }
  ::close(fd);
  return out;
}

InstanceLock::~InstanceLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

}  // namespace calstand::daemon
