// Sample assembly over frame groups, with lost frames and counter wrap-around.
#include <gtest/gtest.h>

#include "protocol/can_signal.hpp"
#include "protocol/sample_assembler.hpp"

namespace calstand::protocol {
namespace {

CanSignalSpec sig(Quantity q, uint32_t frame, int start, int length, double scale,
                  bool is_signed = true) {
  CanSignalSpec s;
  s.quantity = q;
  s.frame_id = frame;
  s.start_bit = start;
  s.length = length;
  s.scale = scale;
  s.is_signed = is_signed;
  return s;
}

// acc in 0x100, gyro in 0x101, counter (4 bits, to exercise wrap) in 0x101 too.
std::vector<CanSignalSpec> layout() {
  return {
      sig(Quantity::acc_x, 0x100, 0, 16, 0.001),       sig(Quantity::acc_y, 0x100, 16, 16, 0.001),
      sig(Quantity::acc_z, 0x100, 32, 16, 0.001),      sig(Quantity::gyro_x, 0x101, 0, 16, 1e-4),
      sig(Quantity::gyro_y, 0x101, 16, 16, 1e-4),      sig(Quantity::gyro_z, 0x101, 32, 16, 1e-4),
      sig(Quantity::counter, 0x101, 48, 4, 1.0, false)};
}

std::pair<CanFrame, CanFrame> frames_for(int k) {
  CanFrame a{0x100, false, false, 0, {}}, g{0x101, false, false, 0, {}};
  for (const CanSignalSpec& s : layout()) {
    const double v =
        s.quantity == Quantity::counter ? k % 16 : 0.001 * k * (1 + static_cast<int>(s.quantity));
    insert_signal(s.frame_id == 0x100 ? a : g, s, v);
  }
  return {a, g};
}

TEST(SampleAssembler, CompletesOnTheSampleFrame) {
  SampleAssembler asm_(layout(), 0x101);
  for (int k = 0; k < 40; ++k) {
    auto [a, g] = frames_for(k);
    EXPECT_FALSE(asm_.on_frame(a));
    auto s = asm_.on_frame(g);
    ASSERT_TRUE(s) << k;
    EXPECT_NEAR(s->values[static_cast<int>(Quantity::acc_y)], 0.002 * k, 0.0005);  // ½ raw step
    EXPECT_NEAR(s->values[static_cast<int>(Quantity::gyro_z)], 0.006 * k, 0.00005);
    EXPECT_EQ(s->counter, static_cast<uint64_t>(k % 16));
  }
  EXPECT_EQ(asm_.counters().samples, 40u);
  EXPECT_EQ(asm_.counters().lost, 0u);  // the 4-bit counter wrapped twice without a loss
  EXPECT_EQ(asm_.counters().incomplete, 0u);
}

TEST(SampleAssembler, CountsLostAndIncompleteSamples) {
  SampleAssembler asm_(layout(), 0x101);
  CanFrame other{0x7AA, false, false, 1, {1}};
  int emitted = 0;
  for (int k = 0; k < 50; ++k) {
    auto [a, g] = frames_for(k);
    if (k == 10 || k == 11 || k == 12) continue;  // three whole samples lost
    if (k == 15) {                                // samples 14 and 15 lose different frames;
      (void)asm_.on_frame(a);                     // 15's gyro frame dropped → 15's acc is
      continue;                                   // carried into 16, which is then complete
    }
    if (k != 20) {
      (void)asm_.on_frame(a);  // 20 loses its acc frame: incomplete
    }
    (void)asm_.on_frame(other);
    if (asm_.on_frame(g)) ++emitted;
  }
  // 50 − 3 lost − sample 15 (no sample frame) − sample 20 (incomplete).
  EXPECT_EQ(emitted, 45);
  EXPECT_EQ(asm_.counters().incomplete, 1u);
  EXPECT_EQ(asm_.counters().lost, 4u);  // 10, 11, 12 and 15 by the counter
  EXPECT_EQ(asm_.counters().frames_ignored, 46u);
}

TEST(SampleAssembler, ShortFramesAreCountedNotDecoded) {
  SampleAssembler asm_(layout(), 0x101);
  auto [a, g] = frames_for(1);
  a.dlc = 4;  // acc_z needs 6 bytes
  (void)asm_.on_frame(a);
  EXPECT_FALSE(asm_.on_frame(g));
  EXPECT_EQ(asm_.counters().short_frames, 1u);
  EXPECT_EQ(asm_.counters().incomplete, 1u);
}

TEST(SampleAssembler, RejectsBadLayouts) {
  auto l = layout();
  l.push_back(sig(Quantity::acc_x, 0x102, 0, 8, 1.0));
  EXPECT_THROW(SampleAssembler(l, 0x101), std::invalid_argument);
  auto m = layout();
  m[0].length = 0;
  EXPECT_THROW(SampleAssembler(m, 0x101), std::invalid_argument);
}

}  // namespace
}  // namespace calstand::protocol
