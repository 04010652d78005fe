#include "api/server/static_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <optional>

#include "api/server/printable.hpp"

namespace calstand::http {

namespace {

constexpr std::size_t kMaxNameBytes = 64;
// The dashboard's files are a few hundred KiB; a bigger file in the directory is a mistake and
// must not become a way to make the daemon allocate.
constexpr off_t kMaxFileBytes = 8 * 1024 * 1024;
constexpr std::string_view kChartJsPath = "/js/chart.js";

struct MimeEntry {
  std::string_view extension;
  std::string_view type;
};
constexpr std::array<MimeEntry, 10> kMimeTable{{
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".json", "application/json"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".ico", "image/x-icon"},
    {".txt", "text/plain; charset=utf-8"},
    {".woff2", "font/woff2"},
}};

bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameBytes || name.front() == '.') return false;
  for (const char c : name) {
    if (!name_char(c)) return false;
  }
  return !StaticFiles::mime_type(name).empty();
}

std::vector<std::pair<std::string, std::string>> security_headers() {
  return {{"Content-Security-Policy", std::string(kDashboardCsp)},
          {"X-Content-Type-Options", "nosniff"},
          {"Referrer-Policy", "no-referrer"},
          {"X-Frame-Options", "DENY"}};
}

StaticReply not_found(std::string_view shown, std::string_view why) {
  return {daemon::ApiReply::error(404, "no file " + printable(shown) + std::string(why)),
          security_headers()};
}

// The first of the files Debian's libjs-chart.js has shipped as its UMD build.
// (Built by append: GCC 12's -Warray-bounds misfires on operator+ of a string_view's copy.)
std::string system_chart_js(std::string_view file) {
  std::string path(kSystemChartJsDir);
  path += '/';
  path += file;
  return path;
}

std::string find_system_chart_js() {
  for (const std::string_view file : {"chart.umd.js", "chart.min.js", "chart.js"}) {
    std::string path = system_chart_js(file);
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return path;
  }
  return system_chart_js("chart.min.js");
}

std::string etag_of(const struct stat& st) {
  char buf[96];
  const auto mtime_ns = static_cast<unsigned long long>(st.st_mtim.tv_sec) * 1000000000ULL +
                        static_cast<unsigned long long>(st.st_mtim.tv_nsec);
  std::snprintf(buf, sizeof buf, "\"%llx-%llx-%llx\"", static_cast<unsigned long long>(st.st_ino),
                static_cast<unsigned long long>(st.st_size), mtime_ns);
  return buf;
}

// If-None-Match is "*" or a comma-separated list of entity tags, weak ones with "W/"; the
// comparison for it is the weak one (RFC 9110 13.1.2).
bool etag_listed(std::string_view header, std::string_view etag) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    std::string_view tag = header.substr(0, comma);
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    while (!tag.empty() && (tag.front() == ' ' || tag.front() == '\t')) tag.remove_prefix(1);
    while (!tag.empty() && (tag.back() == ' ' || tag.back() == '\t')) tag.remove_suffix(1);
    if (tag == "*") return true;
    if (tag.starts_with("W/")) tag.remove_prefix(2);
    if (tag == etag) return true;
  }
  return false;
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::optional<std::string> read_all(int fd, off_t size) {
  std::string out(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return std::nullopt;
    done += static_cast<std::size_t>(n);
  }
  return out;
}

}  // namespace

StaticFiles::StaticFiles(std::string www_dir, std::string chart_js)
    : www_dir_(std::move(www_dir)),
      chart_js_(chart_js.empty() ? find_system_chart_js() : std::move(chart_js)) {}

std::string_view StaticFiles::mime_type(std::string_view name) {
  for (const auto& m : kMimeTable) {
    if (name.size() > m.extension.size() && name.ends_with(m.extension)) return m.type;
  }
  return {};
}

bool StaticFiles::is_static_path(std::string_view path) {
  if (path == "/" || path == kChartJsPath) return true;
  return path.starts_with('/') && valid_name(path.substr(1));
}

StaticReply StaticFiles::serve(std::string_view path, std::string_view if_none_match) const {
  if (path == kChartJsPath) {
    return serve_file(chart_js_, path, mime_type("chart.js"), if_none_match);
  }
  if (!path.starts_with('/')) return not_found(path, "");
  const std::string_view name = path == "/" ? std::string_view("index.html") : path.substr(1);
  if (!valid_name(name)) return not_found(path, "");
  if (www_dir_.empty()) return not_found(path, " (the dashboard is off: daemon.www_dir is empty)");
  return serve_file(www_dir_ + "/" + std::string(name), path, mime_type(name), if_none_match);
}

StaticReply StaticFiles::serve_file(const std::string& file, std::string_view shown,
                                    std::string_view content_type,
                                    std::string_view if_none_match) const {
  // Only the configured Chart.js may be a symlink (Debian's packages use them); a name under
  // the www directory never is, so nothing there can point out of it.
  const bool trusted = file == chart_js_;
  const Fd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | (trusted ? 0 : O_NOFOLLOW)));
  if (fd.get() < 0) return not_found(shown, "");
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode)) return not_found(shown, "");
  if (st.st_size > kMaxFileBytes) return not_found(shown, " (over 8 MiB)");
  StaticReply out{daemon::ApiReply{200, std::string(content_type), {}}, security_headers()};
  const std::string etag = etag_of(st);
  out.headers.emplace_back("ETag", etag);
  // Revalidate every time: a new install of the page is seen at the next load.
  out.headers.emplace_back("Cache-Control", "no-cache");
  if (!if_none_match.empty() && etag_listed(if_none_match, etag)) {
    out.reply.status = 304;
    return out;
  }
  auto body = read_all(fd.get(), st.st_size);
  if (!body) return not_found(shown, " (unreadable)");
  out.reply.body = std::move(*body);
  return out;
}

}  // namespace calstand::http
