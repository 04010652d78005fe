#include "tools/standcal/output_file.hpp"

#include <cstdio>
#include <fstream>

#include "common/located_error.hpp"

namespace calstand::standcal {

void write_file_replacing(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw LocatedError(tmp, 0, "", "cannot create");
    f << text;
    if (!f.flush()) throw LocatedError(tmp, 0, "", "write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw LocatedError(path, 0, "", "cannot rename from " + tmp);
}

}  // namespace calstand::standcal
