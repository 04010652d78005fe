// monotonic_now_ns reads CLOCK_MONOTONIC: it lies between two clock_gettime readings taken
// around it (no timing assertion: only order), and never goes back.

#include <gtest/gtest.h>

#include <ctime>

#include "common/monotonic_clock.hpp"

namespace calstand {
namespace {

int64_t raw_monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

TEST(MonotonicClock, IsClockMonotonicInNanoseconds) {
  for (int i = 0; i < 1000; ++i) {
    const int64_t before = raw_monotonic_ns();
    const int64_t now = monotonic_now_ns();
    const int64_t after = raw_monotonic_ns();
    ASSERT_LE(before, now);
    ASSERT_LE(now, after);
  }
}

TEST(MonotonicClock, NeverGoesBack) {
  int64_t last = monotonic_now_ns();
  for (int i = 0; i < 10000; ++i) {
    const int64_t now = monotonic_now_ns();
    ASSERT_GE(now, last);
    last = now;
  }
}

}  // namespace
}  // namespace calstand
