#pragma once
// The one place config/ touches the file system: a whole file as text, for the standd.toml
// loader and for plans (plans/ parses strings only):
//   plans::parse_plan(config::read_text_file(path), path)
// An unreadable file is a LocatedError "PATH: cannot read the file (reason)".

#include <string>

namespace calstand::config {

std::string read_text_file(const std::string& path);

}  // namespace calstand::config
