#include "storage/event_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace calstand::daemon {

namespace {

Error errno_error(const std::string& what, const std::string& path, int e = errno) {
  return Error{what + " " + path + ": " + std::strerror(e)};
}

}  // namespace

Result<void> append_event(const std::string& path, const LoggedEvent& e) {
  const nlohmann::json line = {{"id", e.id}, {"event", e.event}, {"data", e.data}};
  const std::string bytes =
      line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0640);
  if (fd < 0) return errno_error("open", path);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      return errno_error("write", path, err);
    }
    done += static_cast<std::size_t>(n);
  }
  const int rc = ::fdatasync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return errno_error("fdatasync", path, err);
  return success();
}

Result<EventLogContents> read_event_log(const std::string& path, std::uint64_t after_id) {
  EventLogContents c;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return c;
    return errno_error("open", path);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::size_t start = 0;
  while (start < text.size()) {
    const auto nl = text.find('\n', start);
    if (nl == std::string::npos) break;
    const auto j =
        nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(start),
                              text.begin() + static_cast<std::ptrdiff_t>(nl), nullptr, false);
    if (!j.is_object() || !j.contains("id") || !j["id"].is_number_unsigned() ||
        !j.contains("event") || !j["event"].is_string() || !j.contains("data") ||
        j["id"].get<std::uint64_t>() <= c.last_id)
      break;
    LoggedEvent e{j["id"].get<std::uint64_t>(), j["event"].get<std::string>(), j["data"]};
    c.last_id = e.id;
    if (e.id > after_id) c.events.push_back(std::move(e));
    start = nl + 1;
  }
  c.good_bytes = start;
  c.torn = start < text.size();
  return c;
}

Result<void> truncate_torn_tail(const std::string& path, const EventLogContents& c) {
  if (!c.torn) return success();
  if (::truncate(path.c_str(), static_cast<off_t>(c.good_bytes)) != 0)
    return errno_error("truncate", path);
  return success();
}

}  // namespace calstand::daemon
