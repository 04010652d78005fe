#pragma once
// ListenAddress: the `[daemon] api` value of standd.toml (docs/configuration.md), "unix:PATH" or
// "tcp:HOST:PORT" (HOST may be a bracketed IPv6 literal, PORT 0 picks a free port).
// standctl's `--api` takes the same form.

#include <cstdint>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace calstand::http {

struct ListenAddress {
  enum class Kind { unix_socket, tcp };
  Kind kind = Kind::unix_socket;
  std::string path;  // unix
  std::string host;  // tcp, without brackets
  std::uint16_t port = 0;

  std::string to_string() const;
};

Result<ListenAddress> parse_listen_address(std::string_view text);

}  // namespace calstand::http
