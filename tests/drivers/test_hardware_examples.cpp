// The worked examples of docs/hardware.md must stay true: every ```toml block parses with
// the project's config loader (composed into a whole standd.toml), the DBC example supplies
// the six axes, and the drivers accept the result.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/can_signal_map.hpp"
#include "config/load_config.hpp"
#include "drivers/make_drivers.hpp"
#include "protocol/can_signal.hpp"

namespace calstand::drivers {
namespace {

std::vector<std::string> blocks(const std::string& text, const std::string& lang) {
  std::vector<std::string> out;
  const std::string open = "```" + lang + "\n";
  size_t pos = 0;
  while ((pos = text.find(open, pos)) != std::string::npos) {
    pos += open.size();
    const size_t end = text.find("```", pos);
    out.push_back(text.substr(pos, end - pos));
    pos = end + 3;
  }
  return out;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(HardwareExamples, ParseAndBuildDrivers) {
  const std::string doc = read(CALSTAND_SOURCE_DIR "/docs/hardware.md");
  const auto tomls = blocks(doc, "toml");
  const auto dbcs = blocks(doc, "dbc");
  ASSERT_EQ(tomls.size(), 4u);  // table; slcan+dbc IMU; serial IMU; socketcan IMU
  ASSERT_EQ(dbcs.size(), 1u);

  const auto dbc_path = std::filesystem::temp_directory_path() /
                        ("calstand-hw-" + std::to_string(::getpid()) + ".dbc");
  std::ofstream(dbc_path) << dbcs[0];
  const std::string site = "[site]\nlatitude_deg = 50.0\n\n";
  for (size_t i = 1; i < tomls.size(); ++i) {
    const std::string imu = replace(tomls[i], "/etc/standd/imu.dbc", dbc_path.string());
    config::StandConfig cfg;
    ASSERT_NO_THROW(cfg = config::parse_stand_config(site + tomls[0] + "\n" + imu, "hardware.md"))
        << "example " << i;
    EXPECT_EQ(cfg.table.axes.size(), 2u);
    EXPECT_NO_THROW((void)make_table_driver(cfg.table));
    if (cfg.imu.transport != config::ImuTransport::serial) {
      const auto sigs = config::can_signal_map(cfg.imu);
      EXPECT_EQ(sigs.size(), 8u) << "six axes, counter and temperature from the DBC";
      for (const auto& s : sigs) EXPECT_TRUE(protocol::validate_signal(s).ok());
    }
    EXPECT_NO_THROW((void)make_imu_source(cfg.imu)) << "example " << i;
  }
  std::filesystem::remove(dbc_path);
}

}  // namespace
}  // namespace calstand::drivers
