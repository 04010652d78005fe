// NPY float64 encoder, decoder and memory-mapped reader. Format: numpy's
// "numpy/lib/format.py": magic "\x93NUMPY", version (major, minor), header length (uint16 LE in
// v1, uint32 LE in v2/v3), an ASCII (v3: UTF-8) Python dict literal
// {'descr': '<f8', 'fortran_order': False, 'shape': (N, 7), }, space padding, '\n', data.
#include "formats/npy.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>

#include "common/durable_file.hpp"
#include "common/located_error.hpp"
#include "common/read_file.hpp"

namespace calstand::formats {
namespace {

static_assert(std::endian::native == std::endian::little,
              "calstand's NPY reader views '<f8' data in place: little-endian hosts only");

constexpr std::string_view kMagic{"\x93NUMPY", 6};

[[noreturn]] void fail(const std::string& name, const std::string& key, const std::string& what) {
  throw LocatedError(name, 0, key, what);
}

std::string encode(const double* data, const std::vector<std::size_t>& shape) {
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (";
  std::size_t count = 1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    dict += (shape.size() == 1 || i + 1 < shape.size()) ? "," : "";
    if (i + 1 < shape.size()) dict += " ";
    count *= shape[i];
  }
  dict += "), }";
  // numpy pads magic(6) + version(2) + length(2) + dict + '\n' to a multiple of 64.
  const std::size_t prefix = kMagic.size() + 4;
  std::size_t total = prefix + dict.size() + 1;
  total = (total + 63) / 64 * 64;
  const std::size_t header_len = total - prefix;
  dict.append(header_len - dict.size() - 1, ' ');
  dict += '\n';

  std::string out;
  out.reserve(total + count * sizeof(double));
  out.append(kMagic);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(header_len & 0xff));
  out.push_back(static_cast<char>((header_len >> 8) & 0xff));
  out += dict;
  out.append(reinterpret_cast<const char*>(data), count * sizeof(double));
  return out;
}

// A minimal reader of the Python literal numpy writes: a dict of str → str | bool | tuple[int].
class DictParser {
 public:
  DictParser(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  struct Fields {
    std::optional<std::string> descr;
    std::optional<bool> fortran_order;
    std::optional<std::vector<std::size_t>> shape;
  };

  Fields parse() {
    Fields f;
    skip_ws();
    expect('{');
    for (;;) {
      skip_ws();
      if (peek() == '}') {
        ++i_;
        break;
      }
      const std::string key = string_literal("header key");
      skip_ws();
      expect(':');
      skip_ws();
      if (key == "descr") {
        f.descr = string_literal("descr");
      } else if (key == "fortran_order") {
        f.fortran_order = boolean();
      } else if (key == "shape") {
        f.shape = tuple();
      } else {
        fail(name_, "header", "unknown key '" + key + "'");
      }
      skip_ws();
      if (peek() == ',') ++i_;
    }
    skip_ws();
    if (i_ != s_.size()) fail(name_, "header", "text after the closing '}'");
    return f;
  }

 private:
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t')) ++i_;
  }
  void expect(char c) {
    if (peek() != c)
      fail(name_, "header", std::string("expected '") + c + "' at offset " + std::to_string(i_));
    ++i_;
  }
  std::string string_literal(const char* what) {
    const char q = peek();
    if (q != '\'' && q != '"') fail(name_, what, "expected a quoted string");
    ++i_;
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != q) ++i_;
    if (i_ >= s_.size()) fail(name_, what, "unterminated string");
    std::string out(s_.substr(start, i_ - start));
    ++i_;
    return out;
  }
  bool boolean() {
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    fail(name_, "fortran_order", "expected True or False");
  }
  std::vector<std::size_t> tuple() {
    expect('(');
    std::vector<std::size_t> dims;
    for (;;) {
      skip_ws();
      if (peek() == ')') {
        ++i_;
        break;
      }
      if (peek() < '0' || peek() > '9') fail(name_, "shape", "expected a non-negative integer");
      std::size_t v = 0;
      while (peek() >= '0' && peek() <= '9') {
        const std::size_t digit = static_cast<std::size_t>(peek() - '0');
        if (v > (std::numeric_limits<std::size_t>::max() - digit) / 10)
          fail(name_, "shape", "dimension too large");
        v = v * 10 + digit;
        ++i_;
      }
      dims.push_back(v);
      skip_ws();
      if (peek() == ',')
        ++i_;
      else if (peek() != ')')
        fail(name_, "shape", "expected ',' or ')'");
    }
    return dims;
  }

  std::string_view s_;
  const std::string& name_;
  std::size_t i_ = 0;
};

std::size_t element_count(const std::vector<std::size_t>& shape, const std::string& name) {
  std::size_t count = 1;
  for (std::size_t d : shape) {
    if (d != 0 && count > std::numeric_limits<std::size_t>::max() / sizeof(double) / d)
      fail(name, "shape", "array too large");
    count *= d;
  }
  return count;
}

}  // namespace

std::string encode_npy_f64(const double* data, std::size_t rows, std::size_t cols) {
  return encode(data, {rows, cols});
}

std::string encode_npy_f64_1d(const double* data, std::size_t n) { return encode(data, {n}); }

NpyHeader parse_npy_header(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 10 || bytes.substr(0, 6) != kMagic)
    fail(name, "magic", "not an NPY file (no \\x93NUMPY magic)");
  const auto major = static_cast<unsigned char>(bytes[6]);
  const auto minor = static_cast<unsigned char>(bytes[7]);
  std::size_t header_len = 0;
  std::size_t prefix = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    prefix = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(name, "header", "file ends inside the header length");
    for (int k = 0; k < 4; ++k)
      header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + k])) << (8 * k);
    prefix = 12;
  } else {
    fail(name, "version",
         "unsupported NPY version " + std::to_string(major) + "." + std::to_string(minor) +
             " (1.0, 2.0 and 3.0 are read)");
  }
  if (bytes.size() < prefix + header_len) fail(name, "header", "file ends inside the header");
  const DictParser::Fields f = DictParser(bytes.substr(prefix, header_len), name).parse();
  if (!f.descr) fail(name, "descr", "missing from the header");
  if (*f.descr != "<f8" && *f.descr != "=f8" && *f.descr != "f8")
    fail(name, "descr",
         "dtype '" + *f.descr +
             "' is not supported; expected '<f8' (float64, "
             "little-endian): convert with numpy.asarray(a, dtype='<f8')");
  if (!f.fortran_order) fail(name, "fortran_order", "missing from the header");
  if (*f.fortran_order)
    fail(name, "fortran_order",
         "Fortran-order arrays are not supported; save a C-order array "
         "(numpy.ascontiguousarray)");
  if (!f.shape) fail(name, "shape", "missing from the header");
  if (f.shape->empty() || f.shape->size() > 2)
    fail(name, "shape",
         "expected a 1-D or 2-D array, got " + std::to_string(f.shape->size()) + " dimensions");
  return NpyHeader{*f.shape, prefix + header_len};
}

NpyArray decode_npy_f64(std::string_view bytes, const std::string& name) {
  const NpyHeader h = parse_npy_header(bytes, name);
  const std::size_t count = element_count(h.shape, name);
  const std::size_t have = bytes.size() - h.data_offset;
  if (have != count * sizeof(double))
    fail(name, "data",
         "expected " + std::to_string(count * sizeof(double)) +
             " data bytes for the shape in the header, found " + std::to_string(have));
  NpyArray out;
  out.shape = h.shape;
  out.data.resize(count);
  if (count > 0) std::memcpy(out.data.data(), bytes.data() + h.data_offset, count * sizeof(double));
  return out;
}

namespace {

// The element count of the header's shape, checked against the data bytes of a file of
// `size` bytes: a truncated or padded file is refused, never read short.
std::size_t checked_element_count(const NpyHeader& h, std::size_t size, const std::string& path) {
  const std::size_t count = element_count(h.shape, path);
  if (size - h.data_offset != count * sizeof(double))
    fail(path, "data",
         "expected " + std::to_string(count * sizeof(double)) +
             " data bytes for the shape in the header, found " +
             std::to_string(size - h.data_offset));
  return count;
}

}  // namespace

MappedNpy::MappedNpy(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "", std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    fail(path, "", std::string("cannot stat: ") + std::strerror(err));
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size < 10) {
    ::close(fd);
    fail(path, "magic", "not an NPY file (shorter than its fixed prefix)");
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  const int map_err = errno;
  ::close(fd);  // the mapping keeps the file referenced
  if (map == MAP_FAILED) fail(path, "", std::string("cannot mmap: ") + std::strerror(map_err));
  map_ = map;
  map_bytes_ = size;
  try {
    const std::string_view bytes(static_cast<const char*>(map), size);
    const NpyHeader h = parse_npy_header(bytes, path);
    const std::size_t count = checked_element_count(h, size, path);
    shape_ = h.shape;
    const char* first = bytes.data() + h.data_offset;
    if (reinterpret_cast<std::uintptr_t>(first) % alignof(double) == 0) {
      data_ = reinterpret_cast<const double*>(first);
      // Sequential scans (Allan sums) benefit from aggressive read-ahead.
      ::madvise(map_, map_bytes_, MADV_SEQUENTIAL);
    } else {
      copy_.resize(count);
      if (count > 0) std::memcpy(copy_.data(), first, count * sizeof(double));
      data_ = copy_.data();
      release();
    }
  } catch (...) {
    release();
    throw;
  }
}

MappedNpy::MappedNpy(MappedNpy&& other) noexcept { *this = std::move(other); }

MappedNpy& MappedNpy::operator=(MappedNpy&& other) noexcept {
  if (this != &other) {
    release();
    shape_ = std::move(other.shape_);
    const bool owned = other.data_ == other.copy_.data() && !other.copy_.empty();
    copy_ = std::move(other.copy_);
    data_ = owned ? copy_.data() : other.data_;
    map_ = other.map_;
    map_bytes_ = other.map_bytes_;
    other.map_ = nullptr;
    other.map_bytes_ = 0;
    other.data_ = nullptr;
  }
  return *this;
}

MappedNpy::~MappedNpy() { release(); }

void MappedNpy::release_rows(std::size_t first_row, std::size_t end_row) const {
  if (map_ == nullptr || end_row <= first_row) return;
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t row_bytes = cols() * sizeof(double);
  auto begin = reinterpret_cast<std::uintptr_t>(data_) + first_row * row_bytes;
  auto end = reinterpret_cast<std::uintptr_t>(data_) + std::min(end_row, rows()) * row_bytes;
  begin = (begin + page - 1) / page * page;  // only whole pages inside the range
  end = end / page * page;
  // madvise takes the page-aligned address computed as an integer.
  // NOLINTNEXTLINE(performance-no-int-to-ptr)
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
}

void MappedNpy::release() noexcept {
  if (map_ != nullptr) ::munmap(map_, map_bytes_);
  map_ = nullptr;
  map_bytes_ = 0;
}

namespace {

// Reads exactly `bytes` at `offset` (retrying short reads and EINTR); false at end of file.
bool pread_fully(int fd, void* to, std::size_t bytes, std::size_t offset) {
  auto* out = static_cast<char*>(to);
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, out, bytes, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    out += got;
    offset += static_cast<std::size_t>(got);
    bytes -= static_cast<std::size_t>(got);
  }
  return true;
}

}  // namespace

NpyFileRows::NpyFileRows(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) fail(path, "", std::string("cannot open: ") + std::strerror(errno));
  try {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail(path, "", std::string("cannot stat: ") + std::strerror(errno));
    const auto size = static_cast<std::size_t>(st.st_size);
    // The prefix (magic, version, header length), then the whole header.
    std::string head(std::min<std::size_t>(size, 12), '\0');
    if (size < 10 || !pread_fully(fd_, head.data(), head.size(), 0))
      fail(path, "magic", "not an NPY file (shorter than its fixed prefix)");
    std::size_t header_end = head.size();
    if (head.compare(0, 6, kMagic) == 0 && static_cast<unsigned char>(head[6]) == 1)
      header_end = 10 + (static_cast<unsigned char>(head[8]) |
                         (static_cast<std::size_t>(static_cast<unsigned char>(head[9])) << 8));
    else if (head.size() >= 12 && head.compare(0, 6, kMagic) == 0)
      for (int k = 0; k < 4; ++k)
        header_end += static_cast<std::size_t>(static_cast<unsigned char>(head[8 + k])) << (8 * k);
    head.resize(std::min(size, header_end));
    if (!pread_fully(fd_, head.data(), head.size(), 0)) fail(path, "header", "cannot read");
    const NpyHeader h = parse_npy_header(head, path);
    checked_element_count(h, size, path);
    shape_ = h.shape;
    data_offset_ = h.data_offset;
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

NpyFileRows::~NpyFileRows() {
  if (fd_ >= 0) ::close(fd_);
}

const double* NpyFileRows::read(std::size_t first, std::size_t count) {
  const std::size_t n = count * cols();
  if (buffer_.size() < n) buffer_.resize(n);
  if (first + count > rows() || !pread_fully(fd_, buffer_.data(), n * sizeof(double),
                                             data_offset_ + first * cols() * sizeof(double)))
    fail(path_, "data",
         "cannot read rows " + std::to_string(first) + " to " + std::to_string(first + count) +
             " (the file ends early or is unreadable)");
  return buffer_.data();
}

NpyArray read_npy_f64_file(const std::string& path) {
  return decode_npy_f64(read_file_or_throw(path), path);
}

void write_npy_f64_file(const std::string& path, const double* data, std::size_t rows,
                        std::size_t cols) {
  auto written = write_file_durably(path, encode_npy_f64(data, rows, cols), 0666);
  if (!written) fail(path, "", "cannot write the file (" + written.error().message + ")");
}

}  // namespace calstand::formats
