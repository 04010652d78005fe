// standd.toml and TOML in general against careless input (issue 11): soft limits the
// registers cannot encode, [daemon] min_free_mb, the config read from its text once, and the
// TOML text that toml++ 3.3 would mishandle (non-ASCII where it asks "whitespace?").
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/located_error.hpp"
#include "config/load_config.hpp"
#include "config/toml_prescan.hpp"
#include "config/toml_reader.hpp"

namespace calstand::config {
namespace {

std::string example_text() {
  std::ifstream in(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? s : s.replace(pos, from.size(), to);
}

int line_of(const std::string& text, const std::string& part) {
  const auto pos = text.find(part);
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

// The example's outer axis with a cable wrap of ±180° instead of its slip rings: soft limits
// are what the target and encoder registers must then carry.
std::string limited_example_text() {
  return replace(example_text(), "continuous = true", "min_deg = -180.0\nmax_deg = 180.0");
}

LocatedError error_of(const std::string& text) {
  try {
    parse_stand_config(text, "t.toml");
  } catch (const LocatedError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted";
  return LocatedError("", 0, "", "");
}

const std::string kTarget =
    "target = {register = 0, kind = \"holding\", type = \"int32\", word_order = \"big\", scale = "
    "1.0e-5}";
const std::string kEncoder =
    "encoder = {register = 0, kind = \"input\", type = \"int32\", word_order = \"big\", scale = "
    "1.0e-5}";
const std::string kRate =
    "rate = {register = 2, kind = \"holding\", type = \"int32\", word_order = \"big\", scale = "
    "1.0e-4}";

TEST(AxisEncoding, SoftLimitsTheTargetRegisterCannotHoldAreRefused) {
  // The outer axis's target and encoder are int32 at 1e-5°/count (±21,474°): soft limits of
  // ±40,000° need raw ±4e9, which they cannot hold.
  const std::string text = limited_example_text();
  ASSERT_NE(text.find(kTarget), std::string::npos) << "the example changed; adapt this test";
  const std::string wide = replace(replace(text, "min_deg = -180.0", "min_deg = -40000.0"),
                                   "max_deg = 180.0", "max_deg = 40000.0");
  const auto e = error_of(wide);
  EXPECT_EQ(e.line(), line_of(wide, "min_deg = -40000.0"));
  EXPECT_EQ(e.key(), "table.axis.min_deg");
  EXPECT_NE(
      std::string(e.what()).find("-40000° does not fit the target register (int32 at scale 1e-05)"),
      std::string::npos)
      << e.what();
  // At 1e-4°/count (±214,748°) both registers hold them.
  const std::string coarse = replace(replace(wide, kTarget, replace(kTarget, "1.0e-5", "1.0e-4")),
                                     kEncoder, replace(kEncoder, "1.0e-5", "1.0e-4"));
  EXPECT_NO_THROW(parse_stand_config(coarse, "t.toml"));
}

TEST(AxisEncoding, EncoderAndRateRegistersToo) {
  const std::string text = limited_example_text();
  ASSERT_NE(text.find(kEncoder), std::string::npos) << "the example changed; adapt this test";
  const std::string int32 = "type = \"int32\", word_order = \"big\", scale = 1.0e-5";
  // An int16 encoder at 0.01°/count reads ±327°: enough for ±180°; at 0.001° it is not.
  EXPECT_NO_THROW(parse_stand_config(
      replace(text, kEncoder, replace(kEncoder, int32, "type = \"int16\", scale = 0.01")),
      "t.toml"));
  const auto e = error_of(
      replace(text, kEncoder, replace(kEncoder, int32, "type = \"int16\", scale = 0.001")));
  EXPECT_NE(std::string(e.what()).find("does not fit the encoder register (int16 at scale 0.001)"),
            std::string::npos)
      << e.what();
  // An unsigned target register cannot take a negative soft limit.
  EXPECT_NE(
      std::string(error_of(replace(text, kTarget, replace(kTarget, "int32", "uint32"))).what())
          .find("-180° does not fit the target register (uint32"),
      std::string::npos);
  // 200°/s at 1e-4 needs raw 2e6: fits int32, not int16.
  ASSERT_NE(text.find(kRate), std::string::npos);
  const auto r = error_of(replace(
      text, kRate, replace(kRate, "type = \"int32\", word_order = \"big\"", "type = \"int16\"")));
  EXPECT_EQ(r.key(), "table.axis.max_rate_dps");
  EXPECT_NE(std::string(r.what()).find("200°/s does not fit the rate register (int16"),
            std::string::npos)
      << r.what();
}

TEST(AxisEncoding, AContinuousAxisCarriesATurnEitherWay) {
  // Slip rings and a multi-turn encoder: the registers must hold at least ±360° (the axis
  // goes to the nearest equivalent of a target). int16 at 0.01°/count reads ±327°.
  const std::string text = example_text();
  const std::string int32 = "type = \"int32\", word_order = \"big\", scale = 1.0e-5";
  const auto e =
      error_of(replace(text, kEncoder, replace(kEncoder, int32, "type = \"int16\", scale = 0.01")));
  EXPECT_EQ(e.key(), "table.axis.continuous");
  EXPECT_NE(
      std::string(e.what()).find("-360° does not fit the encoder register (int16 at scale 0.01)"),
      std::string::npos)
      << e.what();
  EXPECT_NO_THROW(parse_stand_config(
      replace(text, kEncoder, replace(kEncoder, int32, "type = \"int16\", scale = 0.02")),
      "t.toml"));
}

TEST(DaemonKeys, MinFreeMb) {
  const std::string text = example_text();
  EXPECT_EQ(parse_stand_config(text, "t.toml").daemon.min_free_mb, 100);
  const std::string with = replace(text, "[daemon]\n", "[daemon]\nmin_free_mb = 0\n");
  EXPECT_EQ(parse_stand_config(with, "t.toml").daemon.min_free_mb, 0);
  const std::string bad = replace(text, "[daemon]\n", "[daemon]\nmin_free_mb = -5\n");
  const auto e = error_of(bad);
  EXPECT_EQ(e.key(), "daemon.min_free_mb");
  EXPECT_EQ(e.line(), line_of(bad, "min_free_mb"));
}

TEST(DaemonKeys, WwwDir) {
  // The dashboard's directory (docs/dashboard.md): the installed one by default, "" turns it off.
  const std::string text = example_text();
  EXPECT_EQ(parse_stand_config(text, "t.toml").daemon.www_dir, "/usr/share/standd/www");
  const std::string dev = replace(text, "[daemon]\n", "[daemon]\nwww_dir = \"/src/www\"\n");
  EXPECT_EQ(parse_stand_config(dev, "t.toml").daemon.www_dir, "/src/www");
  const std::string off = replace(text, "[daemon]\n", "[daemon]\nwww_dir = \"\"\n");
  EXPECT_EQ(parse_stand_config(off, "t.toml").daemon.www_dir, "");
  const std::string bad = replace(text, "[daemon]\n", "[daemon]\nwww_dir = 5\n");
  EXPECT_EQ(error_of(bad).key(), "daemon.www_dir");
}

TEST(LoadConfigText, TheTextGivenIsTheTextParsed) {
  // standd parses the bytes it read (and hashes), with the path only naming the source.
  const auto c = load_stand_config_text(example_text(), "/nonexistent/dir/standd.toml");
  EXPECT_EQ(c.source_path, "/nonexistent/dir/standd.toml");
  EXPECT_EQ(c.daemon.station,
            load_stand_config(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml")
                .daemon.station);
}

// ---- TOML text toml++ 3.3 would mishandle ----

std::string hazard(const std::string& text) {
  const auto e = toml_unicode_hazard(text, "t.toml");
  return e ? e->what() : "";
}

TEST(TomlPrescan, NonAsciiWhereTheParserAsksWhitespaceIsALocatedError) {
  // The fuzzer's findings (fuzz/corpus/toml/regress-*): a bare key, a bare value, a quote
  // inside a bare token.
  EXPECT_EQ(hazard("t°"),
            "t.toml:1: TOML syntax: a key must be ASCII (a non-ASCII character outside quotes)");
  EXPECT_EQ(hazard("\nangles= 135ttttttttt'10°tte\x1f"
                   "dps = "),
            "t.toml:2: TOML syntax: a non-ASCII character outside a string or a comment");
  EXPECT_EQ(hazard("x = 1\n\"ключ\" = 2\n"),
            "t.toml:2: TOML syntax: a key must be ASCII (a non-ASCII character in a quoted key)");
  EXPECT_NE(hazard("[table.\"é\"]\n"), "");
  EXPECT_NE(hazard("a = {b = 1, \"ü\" = 2}\n"), "");
  EXPECT_EQ(hazard("s = \"\"\"\\\n  §\"\"\"\n"),
            "t.toml:2: TOML syntax: after a line-ending backslash the next line must not start "
            "with a non-ASCII "
            "character (write it as \\uXXXX, or keep it on the backslash's line)");
  EXPECT_NE(hazard("s = \"\"\"x\\é\"\"\""), "");
  // The third finding: a backslash, blanks, then a non-ASCII character (no line break).
  EXPECT_NE(hazard("{rorder = \"\"\"g$=\\\\\\       \xef\xba\xbf\\\\  "), "");
  EXPECT_NE(hazard("s = \"\"\"a\\\n\v é\"\"\""), "");
  // Through parse_toml: a LocatedError, never toml++.
  EXPECT_THROW(parse_toml("t°", "t.toml"), LocatedError);
}

TEST(TomlPrescan, NonAsciiInValuesAndCommentsIsUntouched) {
  for (const std::string& ok :
       {std::string("# Prüfstand — §5 °C\nname = \"Prüfung ° 中文\"\n"),
        std::string("a = ['é', \"\"\"multi\nline ü\"\"\", '''lit ö''']\n"),
        std::string("t = {x = \"ß\", y = [\"€\"]}  # ok\n"),
        std::string("s = \"\"\"\\\n  plain then é\"\"\"\n"), example_text()}) {
    EXPECT_EQ(hazard(ok), "") << ok;
    EXPECT_NO_THROW(parse_toml(ok, "t.toml")) << ok;
  }
}

}  // namespace
}  // namespace calstand::config
