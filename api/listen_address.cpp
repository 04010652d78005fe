#include "api/listen_address.hpp"

#include <charconv>

namespace calstand::http {

std::string ListenAddress::to_string() const {
  if (kind == Kind::unix_socket) return "unix:" + path;
  const bool v6 = host.find(':') != std::string::npos;
  return "tcp:" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Result<ListenAddress> parse_listen_address(std::string_view text) {
  ListenAddress a;
  if (text.starts_with("unix:")) {
    a.kind = ListenAddress::Kind::unix_socket;
    a.path = std::string(text.substr(5));
    if (a.path.empty()) return Error{"api address '" + std::string(text) + "': empty socket path"};
    return a;
  }
  if (!text.starts_with("tcp:")) {
    return Error{"api address '" + std::string(text) + "': expected unix:PATH or tcp:HOST:PORT"};
  }
  std::string_view rest = text.substr(4);
  std::string_view host;
  std::string_view port;
  if (rest.starts_with("[")) {
    const auto close = rest.find(']');
    if (close == std::string_view::npos || close + 1 >= rest.size() || rest[close + 1] != ':') {
      return Error{"api address '" + std::string(text) + "': expected tcp:[IPV6]:PORT"};
    }
    host = rest.substr(1, close - 1);
    port = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos) {
      return Error{"api address '" + std::string(text) + "': missing :PORT"};
    }
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  }
  if (host.empty()) return Error{"api address '" + std::string(text) + "': empty host"};
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || port.empty() || value > 65535) {
    return Error{"api address '" + std::string(text) + "': port '" + std::string(port) +
                 "' is not a number 0..65535"};
  }
  a.kind = ListenAddress::Kind::tcp;
  a.host = std::string(host);
  a.port = static_cast<std::uint16_t>(value);
  return a;
}

}  // namespace calstand::http
