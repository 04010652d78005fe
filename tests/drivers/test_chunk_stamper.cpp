// ChunkStamper: the samples one read completes get strictly increasing times ending at the
// read's time, spaced by the measured period when it fits since the previous read.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/chunk_stamper.hpp"

namespace calstand::drivers {
namespace {

std::vector<int64_t> stamp(ChunkStamper& st, int n, int64_t read_t_ns, double rate_hz) {
  for (int i = 0; i < n; ++i) st.add(ImuSample{});
  std::vector<int64_t> t;
  st.flush(read_t_ns, rate_hz, [&](const ImuSample& s) {
    t.push_back(s.t_ns);
    return true;
  });
  return t;
}

TEST(ChunkStamper, SpreadsBackAtTheMeasuredPeriod) {
  ChunkStamper st;
  EXPECT_EQ(stamp(st, 1, 1'000'000'000, 0.0), (std::vector<int64_t>{1'000'000'000}));
  // 4 samples at 1 kHz read 4 ms later: 1 ms apart, the last at the read.
  EXPECT_EQ(stamp(st, 4, 1'004'000'000, 1000.0),
            (std::vector<int64_t>{1'001'000'000, 1'002'000'000, 1'003'000'000, 1'004'000'000}));
}

TEST(ChunkStamper, ShrinksTheSpacingRatherThanReachBehindThePreviousRead) {
  ChunkStamper st;
  stamp(st, 1, 1'000'000'000, 1000.0);
  // 8 samples in 2 ms (a burst after a stall of the sender): 250 µs apart, all after the last.
  const auto t = stamp(st, 8, 1'002'000'000, 1000.0);
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t.back(), 1'002'000'000);
  EXPECT_EQ(t[6], 1'001'750'000);
  EXPECT_GT(t.front(), 1'000'000'000);
}

TEST(ChunkStamper, UnknownRateStillGivesIncreasingTimes) {
  ChunkStamper st;
  const auto t = stamp(st, 3, 5'000, 0.0);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_LT(t[0], t[1]);
  EXPECT_LT(t[1], t[2]);
  EXPECT_EQ(t[2], 5'000);
}

TEST(ChunkStamper, StopsWhenTheHandlerSaysSo) {
  ChunkStamper st;
  for (int i = 0; i < 5; ++i) st.add(ImuSample{});
  int seen = 0;
  st.flush(10'000'000, 1000.0, [&](const ImuSample&) { return ++seen < 2; });
  EXPECT_EQ(seen, 2);
  int after = 0;
  st.flush(20'000'000, 1000.0, [&](const ImuSample&) { return ++after > 0; });
  EXPECT_EQ(after, 0);  // the dropped rest does not come back
}

}  // namespace
}  // namespace calstand::drivers
