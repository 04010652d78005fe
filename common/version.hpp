#pragma once
// The version every program prints for --version and standd writes into its records: the
// project's version (project(VERSION …) in CMakeLists.txt) and, for a build from a git
// checkout, `git describe --always --dirty` of that checkout at build time. The two strings
// come from a source file generated at build time (cmake/write_version.cmake), linked as the
// library calstand_version.

#include <string>

namespace calstand {

// "0.1.0".
const char* version_number();
// "v0.1.0-12-gabc1234", "abc1234-dirty"; empty for a build outside git.
const char* version_git_describe();
// "0.1.0 (git abc1234-dirty)", or "0.1.0" outside git.
std::string version_text();
// "standctl 0.1.0 (git abc1234-dirty)": what --version prints.
std::string version_line(const std::string& program);

}  // namespace calstand
