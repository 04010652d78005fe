#include "common/format_number.hpp"

#include <sstream>

namespace calstand {

std::string message_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace calstand
