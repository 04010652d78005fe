#include "common/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace calstand {

namespace {

std::mutex g_fault_mutex;
WriteFault g_fault;  // test seam: see set_write_fault_for_testing

// The errno a test wants this path's write to fail with, 0 for none.
int injected_fault(const std::string& path) {
  std::lock_guard lock(g_fault_mutex);
  return g_fault ? g_fault(path) : 0;
}

Error errno_error(const std::string& what, const std::string& path, int e = errno) {
  return Error{what + " " + path + ": " + std::strerror(e)};
}

Result<void> fsync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno_error("open", dir);
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0) return errno_error("fsync", dir, e);
  return success();
}

// Writes and syncs `bytes` to the open `fd` (named `tmp` in messages).
Result<void> write_all(int fd, const std::string& tmp, std::string_view bytes) {
  if (const int e = injected_fault(tmp)) return errno_error("write", tmp, e);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno_error("write", tmp);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) return errno_error("fsync", tmp);
  return success();
}

}  // namespace

void set_write_fault_for_testing(WriteFault fault) {
  std::lock_guard lock(g_fault_mutex);
  g_fault = std::move(fault);
}

Result<void> write_file_durably(const std::string& path, std::string_view bytes, mode_t mode) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return errno_error("create", tmp);
  auto written = write_all(fd, tmp, bytes);
  // close() can report a deferred write error (NFS, some FUSE file systems).
  if (::close(fd) != 0 && written) written = errno_error("close", tmp);
  if (written && ::rename(tmp.c_str(), path.c_str()) != 0) written = errno_error("rename", tmp);
  if (!written) {
    // A half-written temporary file is never valid and, on a full disk, holds the space
    // that the failure record needs.
    ::unlink(tmp.c_str());
    return written;
  }
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return fsync_directory(dir.empty() ? "." : dir);  // "out.json" lives in the working directory
}

Result<void> make_directory_durably(const std::string& path) {
  if (const int e = injected_fault(path)) return errno_error("mkdir", path, e);
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return Error{"mkdir " + path + ": " + ec.message()};
  const auto parent = std::filesystem::path(path).parent_path();
  if (auto ok = fsync_directory(path); !ok) return ok;
  return parent.empty() ? success() : fsync_directory(parent.string());
}

}  // namespace calstand
