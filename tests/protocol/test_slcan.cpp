// SLCAN parser: raw bytes in, expected items and counters out (table-driven, gpsd style).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "protocol/slcan.hpp"

namespace calstand::protocol {
namespace {

struct Expect {
  SlcanKind kind;
  uint32_t id = 0;
  bool extended = false;
  bool rtr = false;
  std::vector<uint8_t> data = {};
  std::optional<uint16_t> ts = {};
  uint8_t flags = 0;
};

struct Case {
  const char* name;
  std::string bytes;
  std::vector<Expect> items;
};

std::vector<SlcanItem> drain(SlcanParser& p) {
  std::vector<SlcanItem> out;
  for (SlcanItem it = p.next(); it.kind != SlcanKind::need_more; it = p.next()) out.push_back(it);
  return out;
}

void check(const Case& c, const std::vector<SlcanItem>& got) {
  ASSERT_EQ(got.size(), c.items.size()) << c.name;
  for (size_t i = 0; i < got.size(); ++i) {
    const Expect& e = c.items[i];
    const SlcanItem& g = got[i];
    EXPECT_EQ(g.kind, e.kind) << c.name << " item " << i;
    if (e.kind == SlcanKind::frame) {
      EXPECT_EQ(g.frame.id, e.id) << c.name;
      EXPECT_EQ(g.frame.extended, e.extended) << c.name;
      EXPECT_EQ(g.frame.rtr, e.rtr) << c.name;
      if (!e.rtr) {
        ASSERT_EQ(g.frame.dlc, e.data.size()) << c.name;
        for (size_t k = 0; k < e.data.size(); ++k) EXPECT_EQ(g.frame.data[k], e.data[k]) << c.name;
        for (size_t k = e.data.size(); k < 8; ++k) EXPECT_EQ(g.frame.data[k], 0) << c.name;
      }
      EXPECT_EQ(g.timestamp_ms, e.ts) << c.name;
    }
    if (e.kind == SlcanKind::status) {
      EXPECT_EQ(g.status_flags, e.flags) << c.name;
    }
  }
}

const std::vector<Case>& cases() {
  static const std::vector<Case> k = {
      {"standard frame", "t1232AABB\r", {{SlcanKind::frame, 0x123, false, false, {0xAA, 0xBB}}}},
      {"lower-case hex",
       "t7ff80102030405060aff\r",
       {{SlcanKind::frame, 0x7FF, false, false, {1, 2, 3, 4, 5, 6, 0x0A, 0xFF}}}},
      {"dlc 0", "t0000\r", {{SlcanKind::frame, 0, false, false, {}}}},
      {"extended", "T1ABCDEF03010203\r", {{SlcanKind::frame, 0x1ABCDEF0, true, false, {1, 2, 3}}}},
      {"six trailing digits", "t10011122EA5F\r", {{SlcanKind::bad}}},
      {"timestamp ok",
       "t100111EA5F\r",
       {{SlcanKind::frame, 0x100, false, false, {0x11}, uint16_t{59999}}}},
      {"timestamp 60000 is out of range", "t100111EA60\r", {{SlcanKind::bad}}},
      {"remote std", "r1234\r", {{SlcanKind::frame, 0x123, false, true}}},
      {"remote ext ts",
       "R000000018001F\r",
       {{SlcanKind::frame, 0x1, true, true, {}, uint16_t{0x1F}}}},
      {"status", "F0C\r", {{SlcanKind::status, 0, false, false, {}, {}, 0x0C}}},
      {"acks and nack",
       "\rz\rZ\r\a",
       {{SlcanKind::ack}, {SlcanKind::ack}, {SlcanKind::ack}, {SlcanKind::nack}}},
      {"crlf",
       "t1231AA\r\nt1231BB\r\n",
       {{SlcanKind::frame, 0x123, false, false, {0xAA}},
        {SlcanKind::frame, 0x123, false, false, {0xBB}}}},
      {"std id out of range", "t8001AA\r", {{SlcanKind::bad}}},
      {"ext id out of range", "T200000001AA\r", {{SlcanKind::bad}}},
      {"dlc 9", "t1239\r", {{SlcanKind::bad}}},
      {"bad hex in data", "t1231G0\r", {{SlcanKind::bad}}},
      {"truncated data then frame",
       "t1233AABB\rt1231CC\r",
       {{SlcanKind::bad}, {SlcanKind::frame, 0x123, false, false, {0xCC}}}},
      {"extra characters", "t1231CC1\r", {{SlcanKind::bad}}},
      {"unknown letter",
       "V1013\rt0011FF\r",
       {{SlcanKind::bad}, {SlcanKind::frame, 0x001, false, false, {0xFF}}}},
      {"garbage then BEL", "xx\a", {{SlcanKind::bad}, {SlcanKind::nack}}},
      {"overlong garbage is dropped up to its terminator",
       std::string(100, 'q') + "\rt0011FF\r",
       {{SlcanKind::bad}, {SlcanKind::frame, 0x001, false, false, {0xFF}}}},
      {"binary noise",
       std::string("\x00\xff\x80t", 4) + "\rt0011FF\r",
       {{SlcanKind::bad}, {SlcanKind::frame, 0x001, false, false, {0xFF}}}},
      {"partial line stays buffered", "t1231A", {}},
  };
  return k;
}

TEST(SlcanParser, TableOfByteStreams) {
  for (const Case& c : cases()) {
    SlcanParser p;
    p.feed(c.bytes);
    check(c, drain(p));
  }
}

// The same streams fed one byte at a time must give the same items: the parser may not
// depend on how reads split the stream.
TEST(SlcanParser, ByteAtATimeGivesTheSameItems) {
  for (const Case& c : cases()) {
    SlcanParser p;
    std::vector<SlcanItem> got;
    for (char ch : c.bytes) {
      p.feed(std::string_view(&ch, 1));
      auto part = drain(p);
      got.insert(got.end(), part.begin(), part.end());
    }
    check(c, got);
  }
}

TEST(SlcanParser, CountersCountEachKind) {
  SlcanParser p;
  p.feed("t1231AA\rjunk\r\rF00\r\at1231\r");
  drain(p);
  EXPECT_EQ(p.counters().frames, 1u);
  EXPECT_EQ(p.counters().bad_lines, 2u);  // "junk" and the truncated "t1231"
  EXPECT_EQ(p.counters().acks, 1u);
  EXPECT_EQ(p.counters().nacks, 1u);
  EXPECT_EQ(p.counters().status_replies, 1u);
}

TEST(SlcanParser, UnterminatedGarbageDoesNotGrowTheBuffer) {
  SlcanParser p;
  for (int i = 0; i < 1000; ++i) {
    p.feed(std::string(64, 'x'));
    drain(p);
    ASSERT_LE(p.buffered(), SlcanParser::kMaxLine + 64);
  }
  EXPECT_EQ(p.counters().bad_lines, 1u);  // one over-long line, however long
  p.feed("\rt0010\r");
  auto items = drain(p);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, SlcanKind::frame);
}

TEST(SlcanEncode, RoundTripsRandomFrames) {
  std::mt19937 rng(42);
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.extended = rng() & 1;
    f.rtr = (rng() % 8) == 0;
    f.id = static_cast<uint32_t>(rng()) & (f.extended ? kCanExtendedIdMax : kCanStandardIdMax);
    f.dlc = static_cast<uint8_t>(rng() % 9);
    if (!f.rtr)
      for (int k = 0; k < f.dlc; ++k) f.data[static_cast<size_t>(k)] = static_cast<uint8_t>(rng());
    std::optional<uint16_t> ts;
    if (rng() & 1) ts = static_cast<uint16_t>(rng() % kSlcanTimestampWrapMs);
    SlcanParser p;
    p.feed(encode_slcan(f, ts));
    const SlcanItem it = p.next();
    ASSERT_EQ(it.kind, SlcanKind::frame);
    EXPECT_EQ(it.frame, f);
    EXPECT_EQ(it.timestamp_ms, ts);
    EXPECT_EQ(p.next().kind, SlcanKind::need_more);
  }
}

TEST(SlcanEncode, KnownText) {
  CanFrame f{0x123, false, false, 2, {0xDE, 0xAD}};
  EXPECT_EQ(encode_slcan(f), "t1232DEAD\r");
  EXPECT_EQ(encode_slcan(f, uint16_t{1000}), "t1232DEAD03E8\r");
  CanFrame e{0x18FF00AA, true, false, 1, {0x01}};
  EXPECT_EQ(encode_slcan(e), "T18FF00AA101\r");
  CanFrame r{0x7FF, false, true, 8, {}};
  EXPECT_EQ(encode_slcan(r), "r7FF8\r");
}

TEST(SlcanCommands, BitrateCodes) {
  const std::vector<std::pair<int, const char*>> table = {
      {10000, "S0\r"},  {20000, "S1\r"},  {50000, "S2\r"},  {100000, "S3\r"}, {125000, "S4\r"},
      {250000, "S5\r"}, {500000, "S6\r"}, {800000, "S7\r"}, {1000000, "S8\r"}};
  for (auto [bps, cmd] : table) {
    auto r = slcan_bitrate_command(bps);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(*r, cmd);
    EXPECT_EQ(slcan_bitrate_from_code(cmd[1]), bps);
  }
  auto bad = slcan_bitrate_command(333333);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("333333"), std::string::npos);
  EXPECT_EQ(slcan_open_command(), "O\r");
  EXPECT_EQ(slcan_close_command(), "C\r");
  EXPECT_FALSE(slcan_bitrate_from_code('9'));
}

TEST(SlcanTimestamp, UnwrapsAt60000) {
  SlcanTimestampUnwrapper u;
  EXPECT_EQ(u.unwrap_ms(59990), 59990);
  EXPECT_EQ(u.unwrap_ms(59999), 59999);
  EXPECT_EQ(u.unwrap_ms(5), 60005);
  EXPECT_EQ(u.unwrap_ms(59000), 119000);
  EXPECT_EQ(u.unwrap_ms(10), 120010);
}

}  // namespace
}  // namespace calstand::protocol
