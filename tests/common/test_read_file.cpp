// read_file / read_file_or_throw: the bytes exactly (binary, empty, larger than one read
// buffer), and one message naming the path and the errno's text for each way a read fails.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <random>

#include "common/located_error.hpp"
#include "common/read_file.hpp"
#include "temp_dir.hpp"

namespace calstand {
namespace {

using testing::TempDir;

void put(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(ReadFile, ReturnsTheBytesExactly) {
  TempDir dir;
  std::mt19937 rng(16);              // seeded: bytes of every value, NULs and CRs among them
  std::string bytes(200'000, '\0');  // three reads of the 64 KiB buffer and a partial one
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  put(dir / "blob", bytes);
  auto got = read_file(dir / "blob");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(*got, bytes);
  EXPECT_EQ(read_file_or_throw(dir / "blob"), bytes);
}

TEST(ReadFile, EmptyFileIsEmptyText) {
  TempDir dir;
  put(dir / "empty", "");
  auto got = read_file(dir / "empty");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(*got, "");
}

TEST(ReadFile, MissingFileNamesPathAndReason) {
  TempDir dir;
  const std::string path = dir / "missing.toml";
  auto got = read_file(path);
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().message, path + ": cannot read the file (No such file or directory)");
  try {
    read_file_or_throw(path);
    FAIL() << "no exception";
  } catch (const LocatedError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(std::string(e.what()), got.error().message);
  }
}

TEST(ReadFile, DirectoryIsAnErrorNotEmptyText) {
  TempDir dir;
  auto got = read_file(dir.path());
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().message, dir.path() + ": cannot read the file (Is a directory)");
}

TEST(ReadFile, UnreadableFileSaysPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads a mode-000 file";
  TempDir dir;
  put(dir / "secret", "x");
  ASSERT_EQ(::chmod((dir / "secret").c_str(), 0), 0);
  auto got = read_file(dir / "secret");
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().message, (dir / "secret") + ": cannot read the file (Permission denied)");
}

}  // namespace
}  // namespace calstand
