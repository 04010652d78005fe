#include "tools/standcal/output_file.hpp"

#include "common/durable_file.hpp"
#include "common/located_error.hpp"

namespace calstand::standcal {

void write_file_replacing(const std::string& path, const std::string& text) {
  // 0666: an output file gets what the user's umask allows, like any file a tool creates.
  auto written = write_file_durably(path, text, 0666);
  if (!written)
    throw LocatedError(path, 0, "", "cannot write the file (" + written.error().message + ")");
}

}  // namespace calstand::standcal
