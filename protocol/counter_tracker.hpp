#pragma once
// Loss detection from a sample counter of `bits` bits that wraps at 2^bits: consecutive
// samples should differ by 1; a step of d > 1 means d − 1 samples were lost, a step of 0 is a
// duplicate. (A burst of exactly 2^bits lost samples is invisible; choose a wide counter.)

#include <cstdint>
#include <optional>

namespace calstand::protocol {

class CounterTracker {
 public:
  explicit CounterTracker(int bits)
      : modulus_(bits >= 64 || bits <= 0 ? 0 : (uint64_t{1} << bits)) {}

  // Returns the number of samples lost just before this one.
  uint64_t observe(uint64_t counter) {
    uint64_t lost = 0;
    if (last_) {
      const uint64_t d = modulus_ ? (counter - *last_) % modulus_ : counter - *last_;
      if (d == 0)
        ++duplicates_;
      else
        lost = d - 1;
    }
    last_ = counter;
    lost_ += lost;
    return lost;
  }
  uint64_t lost() const { return lost_; }
  uint64_t duplicates() const { return duplicates_; }

 private:
  uint64_t modulus_;
  std::optional<uint64_t> last_;
  uint64_t lost_ = 0, duplicates_ = 0;
};

}  // namespace calstand::protocol
