#include "config/read_text_file.hpp"

#include "common/read_file.hpp"

namespace calstand::config {

std::string read_text_file(const std::string& path) { return read_file_or_throw(path); }

}  // namespace calstand::config
