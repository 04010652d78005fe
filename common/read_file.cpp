#include "common/read_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/located_error.hpp"

namespace calstand {

namespace {

// The file's bytes into `out`; 0, or the errno that stopped the read.
int read_into(const std::string& path, std::string& out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  char buf[64 * 1024];
  int e = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0) {
      break;
    } else if (errno != EINTR) {
      e = errno;
      break;
    }
  }
  ::close(fd);
  return e;
}

std::string reason(int e) { return std::string("cannot read the file (") + std::strerror(e) + ")"; }

}  // namespace

Result<std::string> read_file(const std::string& path) {
  std::string bytes;
  if (const int e = read_into(path, bytes)) return Error{path + ": " + reason(e)};
  return bytes;
}

std::string read_file_or_throw(const std::string& path) {
  std::string bytes;
  if (const int e = read_into(path, bytes)) throw LocatedError(path, 0, "", reason(e));
  return bytes;
}

}  // namespace calstand
