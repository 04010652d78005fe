// message_number: the short %g form that the config and plan messages print.

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "common/format_number.hpp"

namespace calstand {
namespace {

std::string printf_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

TEST(MessageNumber, IsPrintfG) {
  for (double v : {0.0, -0.0, 1.0, 0.5, 2000.0, 123456.0, 1234567.0, 1e-7, -45.25, 0.1 + 0.2,
                   360.0 - 1e-9, 1e300, std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(message_number(v), printf_g(v)) << v;
  }
}

TEST(MessageNumber, ExamplesAsMessagesShowThem) {
  EXPECT_EQ(message_number(2000.0), "2000");
  EXPECT_EQ(message_number(0.001), "0.001");
  EXPECT_EQ(message_number(1234567.0), "1.23457e+06");
  EXPECT_EQ(message_number(-90.0), "-90");
}

}  // namespace
}  // namespace calstand
