#pragma once
// SHA-256 of the config file's bytes, hex, for the session record: which exact standd.toml
// a result was taken with (OpenSSL's EVP digest).

#include <string>
#include <string_view>

namespace calstand::daemon {

std::string sha256_hex(std::string_view bytes);

}  // namespace calstand::daemon
