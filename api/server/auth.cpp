#include "api/server/auth.hpp"

#include <cstddef>

#include "api/server/static_files.hpp"

namespace calstand::http {

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Fold every byte difference into one accumulator (like OpenSSL's CRYPTO_memcmp): no early
  // exit, no data-dependent branch. The length is not secret; a length mismatch still walks the
  // expected string so that the time does not reveal a prefix match either.
  const std::size_t n = b.size();
  volatile unsigned char diff = static_cast<unsigned char>(a.size() != b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0u;
    diff = static_cast<unsigned char>(diff | (x ^ static_cast<unsigned char>(b[i])));
  }
  return diff == 0;
}

std::optional<std::string_view> bearer_token(std::string_view value) {
  constexpr std::string_view scheme = "bearer";
  if (value.size() <= scheme.size() || value[scheme.size()] != ' ') return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i) {
    char c = value[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != scheme[i]) return std::nullopt;
  }
  std::string_view token = value.substr(scheme.size() + 1);
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
  if (token.empty()) return std::nullopt;
  return token;
}

bool BearerAuth::allows(std::string_view path, std::string_view authorization) const {
  if (!token_) return true;
  // Health and liveness probes carry no secret (docs/api.md).
  if (path == "/v1/health" || path == "/v1/health/live") return true;
  // The dashboard's files hold no data; the page asks for the token and sends it itself.
  if (StaticFiles::is_static_path(path)) return true;
  const auto presented = bearer_token(authorization);
  return presented && constant_time_equal(*presented, *token_);
}

}  // namespace calstand::http
