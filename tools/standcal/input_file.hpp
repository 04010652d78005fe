#pragma once
// Reading a standcal input file (positions.csv) in place: the file is mapped read-only and
// viewed as text, so a solve touches the page cache's pages and copies nothing. A file read
// through a stringstream is copied twice into freshly grown strings, and on a VM every new
// page is a fault: that was 40 % of a 1,000-row `standcal solve` process's page faults.
#include <cstddef>
#include <string>
#include <string_view>

namespace calstand::standcal {

class MappedTextFile {
 public:
  // Throws LocatedError naming the file when it cannot be opened, stat'ed or mapped.
  explicit MappedTextFile(const std::string& path);
  MappedTextFile(const MappedTextFile&) = delete;
  MappedTextFile& operator=(const MappedTextFile&) = delete;
  ~MappedTextFile();

  std::string_view text() const { return {static_cast<const char*>(data_), size_}; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace calstand::standcal
