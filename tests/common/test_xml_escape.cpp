// xml_escape: what JUnit files and SVG plots put into attributes and text. The expected strings
// are written out by hand from the XML 1.0 rules, not produced by the function.
#include <gtest/gtest.h>

#include <string>

#include "common/xml_escape.hpp"

namespace calstand {
namespace {

TEST(XmlEscape, TheFiveMarkupCharactersBecomeReferences) {
  EXPECT_EQ(xml_escape(R"(a<b & "c" > 'd')"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
}

TEST(XmlEscape, ForbiddenControlCharactersAreDroppedWhitespaceKept) {
  const std::string in = std::string("x\x01y\x1f") + "\t\n\r" + std::string(1, '\0') + "z";
  EXPECT_EQ(xml_escape(in), "xy\t\n\rz");
}

TEST(XmlEscape, Utf8PassesUnchanged) {
  EXPECT_EQ(xml_escape("σ bias ≤ 3 µrad"), "σ bias ≤ 3 µrad");
}

}  // namespace
}  // namespace calstand
