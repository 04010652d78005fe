#include "config/read_text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/located_error.hpp"

namespace calstand::config {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LocatedError(path, 0, "", std::string("cannot read the file (") +
                                               std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw LocatedError(path, 0, "", "cannot read the file");
  return text.str();
}

}  // namespace calstand::config
