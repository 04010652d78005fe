// [lab] of standd.toml: the lab database's keys, with located errors like every other key.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "common/located_error.hpp"
#include "config/load_config.hpp"
#include "tests/config/minimal_stand_toml.hpp"

namespace calstand::config {
namespace {

const char* kStand = test::kMinimalStandToml;
// The line of "[lab]" in kStand + "\n" + lab.
const int kLabLine = static_cast<int>(std::count(kStand, kStand + std::strlen(kStand), '\n')) + 2;

LocatedError lab_error_of(const std::string& lab) {
  try {
    parse_stand_config(std::string(kStand) + "\n" + lab, "t.toml");
  } catch (const LocatedError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << lab;
  return LocatedError("", 0, "", "");
}

TEST(LabConfig, AbsentMeansNoLabDatabase) {
  const StandConfig c = parse_stand_config(kStand, "t.toml");
  EXPECT_FALSE(c.lab.enabled());
}

TEST(LabConfig, KeysAndDefaults) {
  const StandConfig c = parse_stand_config(
      std::string(kStand) +
          "\n[lab]\ndatabase = \"postgresql://standd@db.lab:5432/calstand\"\n"
          "password_file = \"/etc/standd/lab-password\"\nstatement_timeout_ms = 2000\n",
      "t.toml");
  EXPECT_TRUE(c.lab.enabled());
  EXPECT_EQ(c.lab.database, "postgresql://standd@db.lab:5432/calstand");
  EXPECT_EQ(c.lab.database_line, kLabLine + 1);
  EXPECT_EQ(c.lab.password_file, "/etc/standd/lab-password");
  EXPECT_EQ(c.lab.password_file_line, kLabLine + 2);
  EXPECT_EQ(c.lab.connect_timeout_s, 5);
  EXPECT_EQ(c.lab.statement_timeout_ms, 2000);
}

TEST(LabConfig, BadValuesNameLineAndKey) {
  struct Case {
    const char* lab;
    int line;
    const char* key;
    const char* what;
  };
  const Case cases[] = {
      {"[lab]\ndatabase = \"mysql://x@y/z\"\n", kLabLine + 1, "lab.database", "postgresql://"},
      {"[lab]\ndatabase = \"postgresql://standd:secret@db/calstand\"\n", kLabLine + 1,
       "lab.database", "password"},
      {"[lab]\ndatabase = \"postgresql://standd@db/calstand?password=x\"\n", kLabLine + 1,
       "lab.database", "password"},
      {"[lab]\ndatabase = 5\n", kLabLine + 1, "lab.database", "expected a string"},
      {"[lab]\ndatabase = \"postgresql://db/c\"\nconnect_timeout_s = 0\n", kLabLine + 2,
       "lab.connect_timeout_s", "1..60"},
      {"[lab]\ndatabase = \"postgresql://db/c\"\npassword = \"x\"\n", kLabLine + 2, "lab.password",
       "unknown key"},
      {"[lab]\npassword_file = \"/x\"\n", kLabLine + 1, "lab.password_file", "lab.database"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.lab);
    const LocatedError e = lab_error_of(c.lab);
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace calstand::config
