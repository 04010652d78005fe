#pragma once
// Text for XML and SVG attributes and character data: the five markup characters as entity
// references, and the control characters XML 1.0 forbids (even as references) dropped.

#include <string>
#include <string_view>

namespace calstand {

std::string xml_escape(std::string_view text);

}  // namespace calstand
