#include "tools/standcal/input_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/located_error.hpp"

namespace calstand::standcal {

namespace {

[[noreturn]] void fail(const std::string& path, int err) {
  throw LocatedError(path, 0, "", std::string("cannot read the file (") + std::strerror(err) + ")");
}

}  // namespace

MappedTextFile::MappedTextFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const int err = S_ISREG(st.st_mode) ? errno : EINVAL;
    ::close(fd);
    fail(path, err);
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    // MAP_POPULATE: the whole (small) file in one call instead of a fault every 64 KB.
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    const int err = errno;
    if (data_ == MAP_FAILED) {
      ::close(fd);
      data_ = nullptr;
      fail(path, err);
    }
  }
  ::close(fd);  // the mapping keeps the file referenced
}

MappedTextFile::~MappedTextFile() {
  if (data_ != nullptr) ::munmap(data_, size_);
}

}  // namespace calstand::standcal
