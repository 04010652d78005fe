#pragma once
// NPY files of float64 (docs/formats.md raw samples: shape (N, 7), columns t, acc_x…z, gyro_x…z).
//
// Only what calstand writes and reads: dtype '<f8' (also '=f8' on this little-endian host),
// C order, 1-D or 2-D shape. Anything else (other dtypes, big-endian, Fortran order, object
// arrays) is rejected with a LocatedError naming the file and the header field, never guessed.
// The encoder writes format version 1.0 with the header padded by spaces to a multiple of 64
// bytes and ended by '\n', byte for byte what numpy.save writes, so numpy.load reads it and
// mapped data starts 64-byte aligned. The decoder accepts versions 1.0, 2.0 and 3.0.
//
// Large recordings (10⁷ × 7 doubles = 560 MB) are read through MappedNpy: the file is
// mmap()ed read-only and rows are viewed in place, so reading costs no second copy.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace calstand::formats {

// A decoded float64 array. shape has one or two entries; data is row-major (C order).
struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<double> data;

  std::size_t rows() const { return shape.empty() ? 0 : shape[0]; }
  std::size_t cols() const { return shape.size() < 2 ? 1 : shape[1]; }
  double at(std::size_t row, std::size_t col) const { return data[row * cols() + col]; }
};

// NPY v1.0 bytes of a rows × cols row-major array (shape (rows, cols)).
std::string encode_npy_f64(const double* data, std::size_t rows, std::size_t cols);
// NPY v1.0 bytes of a 1-D array (shape (n,)).
std::string encode_npy_f64_1d(const double* data, std::size_t n);

// Parses NPY bytes; `name` is the file name used in errors. Throws calstand::LocatedError.
NpyArray decode_npy_f64(std::string_view bytes, const std::string& name);

// The header of an NPY file, as far as calstand needs it.
struct NpyHeader {
  std::vector<std::size_t> shape;
  std::size_t data_offset = 0;  // bytes from the file start to the first element
};
// Parses and validates the header of `bytes` (which may be only the file's first few KB as
// long as the header is complete). Throws calstand::LocatedError.
NpyHeader parse_npy_header(std::string_view bytes, const std::string& name);

// A read-only memory map of a float64 NPY file. Move-only; unmaps on destruction.
// When the data happens not to be 8-byte aligned (a hand-made header) the data are copied
// into an owned buffer instead, so data() is always a valid `const double*`.
class MappedNpy {
 public:
  explicit MappedNpy(const std::string& path);  // throws calstand::LocatedError
  MappedNpy(MappedNpy&& other) noexcept;
  MappedNpy& operator=(MappedNpy&& other) noexcept;
  MappedNpy(const MappedNpy&) = delete;
  MappedNpy& operator=(const MappedNpy&) = delete;
  ~MappedNpy();

  const std::vector<std::size_t>& shape() const { return shape_; }
  std::size_t rows() const { return shape_.empty() ? 0 : shape_[0]; }
  std::size_t cols() const { return shape_.size() < 2 ? 1 : shape_[1]; }
  const double* data() const { return data_; }

  // Tells the kernel that rows [first_row, end_row) will not be read again soon: their pages
  // leave this process's resident set (they stay in the page cache and fault back in if read).
  // A single sequential pass over a file larger than RAM headroom then never holds more than
  // the part in flight. A no-op for the copied (unaligned) case.
  void release_rows(std::size_t first_row, std::size_t end_row) const;

 private:
  void release() noexcept;
  std::vector<std::size_t> shape_;
  const double* data_ = nullptr;
  void* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  std::vector<double> copy_;
};

// The rows of a float64 NPY file read in order, a chunk at a time, with pread into one
// reused buffer: only the chunk is resident. For one sequential pass over a large file
// (standcal allan) this measured cheaper than MappedNpy on the 2-core VM even though the map's
// faults are now cheap (560 MB of page cache in large folios faults in for ~11 ms): the copy
// (70–100 ms of kernel time) lands in a buffer that stays in cache, while the reader's first
// reads of mapped rows wait on memory and 4 KB TLB misses, which cost more user time
// (docs/performance.md). Non-copyable; closes the file on destruction.
class NpyFileRows {
 public:
  explicit NpyFileRows(const std::string& path);  // throws calstand::LocatedError
  NpyFileRows(const NpyFileRows&) = delete;
  NpyFileRows& operator=(const NpyFileRows&) = delete;
  ~NpyFileRows();

  const std::vector<std::size_t>& shape() const { return shape_; }
  std::size_t rows() const { return shape_.empty() ? 0 : shape_[0]; }
  std::size_t cols() const { return shape_.size() < 2 ? 1 : shape_[1]; }

  // Rows [first, first + count), row-major, valid until the next call. Throws LocatedError
  // when the file cannot be read (or has shrunk).
  const double* read(std::size_t first, std::size_t count);

 private:
  std::string path_;
  int fd_ = -1;
  std::vector<std::size_t> shape_;
  std::size_t data_offset_ = 0;
  std::vector<double> buffer_;
};

// Whole-file helpers. read_npy_f64_file copies into memory (small files); write replaces the
// file atomically and durably (common/durable_file.hpp). Both throw calstand::LocatedError.
NpyArray read_npy_f64_file(const std::string& path);
void write_npy_f64_file(const std::string& path, const double* data, std::size_t rows,
                        std::size_t cols);

}  // namespace calstand::formats
