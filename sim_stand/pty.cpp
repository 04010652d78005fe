#include "sim_stand/pty.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace calstand::sim {
namespace {

Error sys_error(const std::string& what) { return Error{what + ": " + std::strerror(errno)}; }

}  // namespace

Result<Pty> Pty::open(const std::string& link_path) {
  Pty p;
  p.master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (p.master_ < 0) return sys_error("posix_openpt");
  if (::grantpt(p.master_) != 0 || ::unlockpt(p.master_) != 0) return sys_error("grantpt");
  char name[128];
  if (::ptsname_r(p.master_, name, sizeof name) != 0) return sys_error("ptsname");
  p.slave_path_ = name;
  p.slave_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (p.slave_ < 0) return sys_error("open " + p.slave_path_);
  termios tio{};
  if (::tcgetattr(p.slave_, &tio) != 0) return sys_error("tcgetattr");
  ::cfmakeraw(&tio);
  if (::tcsetattr(p.slave_, TCSANOW, &tio) != 0) return sys_error("tcsetattr");
  if (!link_path.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path link(link_path);
    if (link.has_parent_path()) fs::create_directories(link.parent_path(), ec);
    const fs::file_status st = fs::symlink_status(link, ec);
    if (fs::exists(st) && !fs::is_symlink(st)) {
      return Error{"refusing to replace " + link_path + ": it exists and is not a symlink"};
    }
    fs::remove(link, ec);
    fs::create_symlink(p.slave_path_, link, ec);
    if (ec) return Error{"symlink " + link_path + " -> " + p.slave_path_ + ": " + ec.message()};
    p.link_ = link_path;
  }
  return p;
}

Pty::Pty(Pty&& o) noexcept
    : master_(o.master_),
      slave_(o.slave_),
      slave_path_(std::move(o.slave_path_)),
      link_(std::move(o.link_)) {
  o.master_ = o.slave_ = -1;
  o.link_.clear();
}

Pty::~Pty() {
  if (!link_.empty()) {
    std::error_code ec;
    // Only our own link: someone may have replaced it meanwhile.
    if (std::filesystem::read_symlink(link_, ec) == slave_path_) std::filesystem::remove(link_, ec);
  }
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

}  // namespace calstand::sim
