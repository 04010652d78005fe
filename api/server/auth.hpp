#pragma once
// Bearer-token authentication of the TCP listener (docs/api.md: every route but /v1/health needs
// `Authorization: Bearer <token>` on TCP; the Unix socket relies on its 0660 file mode).
// The comparison takes time independent of where the strings differ, so a remote client can
// not learn the token one byte at a time from response latency.

#include <optional>
#include <string>
#include <string_view>

namespace calstand::http {

// True when a and b are equal. Time depends only on the lengths, never on the contents.
bool constant_time_equal(std::string_view a, std::string_view b);

// The token of an `Authorization` field value of the form `Bearer <token>` (scheme case
// insensitive, RFC 6750), or nullopt when the value has another form.
std::optional<std::string_view> bearer_token(std::string_view value);

// Whether the request may proceed: true when no token is configured, when the path needs no
// token (the health probes and the dashboard's static files), or when the Authorization value
// carries the configured token.
class BearerAuth {
 public:
  explicit BearerAuth(std::optional<std::string> token) : token_(std::move(token)) {}
  bool required() const { return token_.has_value(); }
  bool allows(std::string_view path, std::string_view authorization) const;

 private:
  std::optional<std::string> token_;
};

}  // namespace calstand::http
