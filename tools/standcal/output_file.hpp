#pragma once
// Writing a standcal output file (result.json, Allan JSON, Kalibr YAML) so that a reader never
// sees half of it, even after a crash: common/durable_file.hpp (PATH.tmp, fsync, rename).
#include <string>

namespace calstand::standcal {

// Throws LocatedError naming the file when it cannot be created, written or renamed.
void write_file_replacing(const std::string& path, const std::string& text);

}  // namespace calstand::standcal
