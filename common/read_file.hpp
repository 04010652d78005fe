#pragma once
// A whole file as bytes: configs, plans, DBC files, CSV and .npy inputs, stored session files.
// Every reader says the same thing when it cannot: "PATH: cannot read the file (No such file
// or directory)" — the path and the errno's text (EACCES, EISDIR for a directory, EIO).

#include <string>

#include "common/result.hpp"

namespace calstand {

Result<std::string> read_file(const std::string& path);

// The same for input that is reported as a LocatedError (file PATH, line 0, no key; what()
// is the message above): config, plans, CSV inputs.
std::string read_file_or_throw(const std::string& path);

}  // namespace calstand
