#pragma once
// Durable writes: a session's finished step must survive a crash or a power cut, and a tool's
// output file is either the old one or the new one. Each file is written to NAME.tmp, fsync()ed,
// renamed over NAME, and the directory is fsync()ed so that the rename itself is on disk. A reader
// therefore sees the old or the new file, never a torn one. When any of it fails (ENOSPC, EIO, …)
// NAME.tmp is removed and the error names the file and the errno's text ("No space left on
// device"). Session files are created 0640 (the process umask, 0027 in standd, can only narrow
// that); the tools' output files pass 0666 and get what the user's umask allows, as any file they
// create.

#include <sys/types.h>

#include <functional>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace calstand {

Result<void> write_file_durably(const std::string& path, std::string_view bytes,
                                mode_t mode = 0640);
Result<void> make_directory_durably(const std::string& path);  // mkdir -p, fsync of the parent

// Test seam: `fault(path)` returning an errno makes the write of that NAME.tmp (or the mkdir
// of that directory) fail with it, as a full or failing disk would; 0 lets it through. An
// empty function removes the seam. For in-process tests of the paths a tmpfs cannot reach
// (EIO); the real-disk tests use a full tmpfs.
using WriteFault = std::function<int(const std::string& path)>;
void set_write_fault_for_testing(WriteFault fault);

}  // namespace calstand
