// write_file_durably as the tools use it: a relative name (the working directory is synced),
// the mode the caller asks for, and no PATH.tmp left behind. The daemon's fault paths
// (ENOSPC, EIO) are tested in tests/daemon/test_storage_faults.cpp.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "common/durable_file.hpp"
#include "common/read_file.hpp"
#include "temp_dir.hpp"

namespace calstand {
namespace {

using testing::TempDir;

mode_t mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

TEST(DurableFile, RelativeNameInTheWorkingDirectory) {
  TempDir dir;
  const auto before = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  auto written = write_file_durably("out.json", "{}\n", 0666);
  std::filesystem::current_path(before);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_EQ(read_file(dir / "out.json").value(), "{}\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.json.tmp"));
}

TEST(DurableFile, ModeIsTheCallersUnderTheUmask) {
  TempDir dir;
  const mode_t old_umask = ::umask(022);
  ASSERT_TRUE(write_file_durably(dir / "session.json", "a").ok());
  ASSERT_TRUE(write_file_durably(dir / "report.xml", "b", 0666).ok());
  ::umask(old_umask);
  EXPECT_EQ(mode_of(dir / "session.json"), 0640u);
  EXPECT_EQ(mode_of(dir / "report.xml"), 0644u);
}

TEST(DurableFile, ReplacesAndLeavesNoTemporary) {
  TempDir dir;
  ASSERT_TRUE(write_file_durably(dir / "x", "one").ok());
  ASSERT_TRUE(write_file_durably(dir / "x", "two").ok());
  EXPECT_EQ(read_file(dir / "x").value(), "two");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.tmp"));
  auto failed = write_file_durably(dir / "no/such/dir/x", "y");
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message,
            "create " + (dir / "no/such/dir/x.tmp") + ": No such file or directory");
}

}  // namespace
}  // namespace calstand
