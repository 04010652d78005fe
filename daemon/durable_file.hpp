#pragma once
// Durable writes for the session directory: a finished step must survive a crash or a power
// cut (SPEC §7). Each file is written to NAME.tmp, fsync()ed, renamed over NAME, and the
// directory is fsync()ed so that the rename itself is on disk. A reader therefore sees the old
// or the new file, never a torn one.

#include <string>
#include <string_view>

#include "common/result.hpp"

namespace calstand::daemon {

Result<void> write_file_durably(const std::string& path, std::string_view bytes);
Result<void> make_directory_durably(const std::string& path);  // mkdir -p, fsync of the parent
Result<std::string> read_whole_file(const std::string& path);

}  // namespace calstand::daemon
