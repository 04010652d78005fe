#pragma once
// A scratch directory of the build tree for one test file, and numpy scripts run from it: one
// script per test, named after it, since ctest may run a file's tests in parallel.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace calstand::noise_test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(CALSTAND_BINARY_DIR) / "test_tmp" / name;
  std::filesystem::create_directories(d);
  return d;
}

inline std::string current_test() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// Runs `code` with Debian's python3 (numpy); its exit status.
inline int run_python(const std::filesystem::path& dir, const std::string& code) {
  const std::filesystem::path script = dir / (current_test() + ".py");
  std::ofstream(script) << code;
  return std::system(("/usr/bin/python3 " + script.string()).c_str());
}

}  // namespace calstand::noise_test
