#pragma once
// StaticFiles: the dashboard's files (docs/dashboard.md), served by standd beside the API.
// Flat names only: `/` is index.html, `/NAME.EXT` a regular file directly in the www
// directory, `/js/chart.js` the system's Chart.js (Debian's libjs-chart.js). Everything else is
// not a static path, so the API's routes and this namespace never overlap.
//
// Path traversal is impossible by construction: a name is 1..64 of [A-Za-z0-9._-], does not
// start with '.', and ends in an extension of the MIME table, so it can hold neither a '/' nor
// a '%' nor a "..". The file is opened with O_NOFOLLOW (a symlink, even one pointing inside,
// is refused) and served only when fstat says it is a regular file.
//
// Every reply, 404 included, carries the security headers (a strict Content-Security-Policy,
// X-Content-Type-Options: nosniff, Referrer-Policy: no-referrer); a file's reply has a strong
// ETag from its inode, size and modification time, and If-None-Match gets 304 without a body.
// No socket, no clock: tests call serve() on a temporary directory.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/server/api_backend.hpp"

namespace calstand::http {

// Where Debian's libjs-chart.js puts the UMD build (3.x: chart.min.js, 4.x: chart.umd.js).
inline constexpr std::string_view kSystemChartJsDir = "/usr/share/javascript/chart.js";

inline constexpr std::string_view kDashboardCsp =
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'none'; "
    "form-action 'self'; frame-ancestors 'none'";

struct StaticReply {
  daemon::ApiReply reply;
  std::vector<std::pair<std::string, std::string>> headers;
};

class StaticFiles {
 public:
  // `www_dir`: the dashboard's directory ("" serves nothing: every static path is 404).
  // `chart_js`: the Chart.js file served at /js/chart.js ("" looks in kSystemChartJsDir).
  explicit StaticFiles(std::string www_dir, std::string chart_js = {});

  // Whether `path` (no query) names a static file: "/", "/js/chart.js", or "/NAME.EXT" with a
  // NAME.EXT as above. Such paths need no token (the page asks for it, docs/dashboard.md).
  static bool is_static_path(std::string_view path);
  // The MIME type of a file name by its extension; empty for a name outside the table.
  static std::string_view mime_type(std::string_view name);

  // GET `path`: 200 with the file, 304 when `if_none_match` lists its ETag, 404 JSON for a
  // path that names no servable file (also for a non-static path).
  StaticReply serve(std::string_view path, std::string_view if_none_match) const;

  const std::string& www_dir() const { return www_dir_; }
  const std::string& chart_js() const { return chart_js_; }

 private:
  StaticReply serve_file(const std::string& file, std::string_view shown,
                         std::string_view content_type, std::string_view if_none_match) const;

  std::string www_dir_;
  std::string chart_js_;
};

}  // namespace calstand::http
