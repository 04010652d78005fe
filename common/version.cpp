#include "common/version.hpp"

namespace calstand {

std::string version_text() {
  std::string text = version_number();
  const std::string describe = version_git_describe();
  if (!describe.empty()) text += " (git " + describe + ")";
  return text;
}

std::string version_line(const std::string& program) { return program + " " + version_text(); }

}  // namespace calstand
