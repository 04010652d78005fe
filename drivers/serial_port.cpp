#include "drivers/serial_port.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace calstand::drivers {

namespace {

std::string sp_error(const std::string& what) {
  char* msg = sp_last_error_message();
  std::string out = what + ": " + (msg ? msg : "unknown error");
  if (msg) sp_free_error_message(msg);
  return out;
}

std::string hex4(uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

Result<void> make_raw(int fd, int baud, const std::string& path) {
  const auto speed = termios_speed(baud);
  if (!speed) return Error{path + ": baud rate " + std::to_string(baud) + " is not supported"};
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return Error{path + ": tcgetattr: " + std::strerror(errno)};
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  // VMIN 1: with VMIN 0 a non-blocking read of an empty tty returns 0, which Asio (rightly)
  // takes for end of stream; with VMIN 1 it returns EAGAIN.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, *speed);
  cfsetospeed(&tio, *speed);
  if (tcsetattr(fd, TCSANOW, &tio) != 0)
    return Error{path + ": tcsetattr: " + std::strerror(errno)};
  return success();
}

// Bytes that waited in the line before the open are not this session's: flush what the kernel
// holds, then read (non-blocking) and discard what came in meanwhile — the first read.
void drop_waiting_input(int fd) {
  ::tcflush(fd, TCIFLUSH);
  char buf[4096];
  for (int i = 0; i < 16 && ::read(fd, buf, sizeof buf) > 0; ++i) {
  }
}

}  // namespace

std::optional<unsigned> termios_speed(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    default:
      return std::nullopt;
  }
}

Result<std::optional<UsbDeviceName>> parse_usb_device_name(std::string_view device) {
  constexpr std::string_view kPrefix = "usb:";
  if (device.substr(0, kPrefix.size()) != kPrefix) return std::optional<UsbDeviceName>{};
  const std::string text(device);
  const std::string_view rest = device.substr(kPrefix.size());
  auto hex16 = [](std::string_view s, uint16_t& out) {
    if (s.empty() || s.size() > 4) return false;
    unsigned v = 0;
    for (char c : s) {
      int d;
      if (c >= '0' && c <= '9')
        d = c - '0';
      else if (c >= 'a' && c <= 'f')
        d = c - 'a' + 10;
      else if (c >= 'A' && c <= 'F')
        d = c - 'A' + 10;
      else
        return false;
      v = v * 16 + static_cast<unsigned>(d);
    }
    out = static_cast<uint16_t>(v);
    return true;
  };
  const size_t c1 = rest.find(':');
  if (c1 == std::string_view::npos) {
    return Error{"device \"" + text + "\": expected usb:VID:PID[:SERIAL] with hex VID and PID"};
  }
  const size_t c2 = rest.find(':', c1 + 1);
  UsbDeviceName name;
  const std::string_view pid =
      c2 == std::string_view::npos ? rest.substr(c1 + 1) : rest.substr(c1 + 1, c2 - c1 - 1);
  if (!hex16(rest.substr(0, c1), name.vid) || !hex16(pid, name.pid)) {
    return Error{"device \"" + text + "\": expected usb:VID:PID[:SERIAL] with hex VID and PID"};
  }
  if (c2 != std::string_view::npos) {
    name.serial = std::string(rest.substr(c2 + 1));
    if (name.serial->empty()) return Error{"device \"" + text + "\": empty serial number"};
  }
  return std::optional<UsbDeviceName>{name};
}

Result<std::string> match_usb_port(const UsbDeviceName& name, const std::vector<PortInfo>& ports) {
  std::vector<const PortInfo*> hits;
  for (const PortInfo& p : ports) {
    if (p.usb_vid != name.vid || p.usb_pid != name.pid) continue;
    if (name.serial && p.usb_serial != *name.serial) continue;
    hits.push_back(&p);
  }
  const std::string wanted =
      "usb:" + hex4(name.vid) + ":" + hex4(name.pid) + (name.serial ? ":" + *name.serial : "");
  if (hits.size() == 1) return hits[0]->path;
  if (hits.empty()) {
    std::string seen;
    for (const PortInfo& p : ports) {
      if (!p.usb_vid) continue;
      seen += (seen.empty() ? "" : ", ") + p.path + " (usb:" + hex4(*p.usb_vid) + ":" +
              hex4(*p.usb_pid) + (p.usb_serial.empty() ? "" : ":" + p.usb_serial) + ")";
    }
    return Error{"no serial port matches " + wanted +
                 (seen.empty() ? "; no USB serial ports found" : "; found " + seen)};
  }
  std::string list;
  for (const PortInfo* p : hits) {
    list += (list.empty() ? "" : ", ") + p->path +
            (p->usb_serial.empty() ? "" : " serial " + p->usb_serial);
  }
  return Error{std::to_string(hits.size()) + " serial ports match " + wanted + " (" + list +
               "); add the serial number: usb:VID:PID:SERIAL"};
}

Result<std::string> resolve_device(const std::string& device) {
  auto usb = parse_usb_device_name(device);
  if (!usb) return usb.error();
  if (!*usb) {
    if (device.empty()) return Error{"no device given"};
    return device;
  }
  auto ports = list_serial_ports();
  if (!ports) return ports.error();
  return match_usb_port(**usb, *ports);
}

bool is_pseudo_terminal(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  // Unix98 pty slaves use majors 136–143 (Documentation/admin-guide/devices.txt).
  const unsigned maj = major(st.st_rdev);
  return maj >= 136 && maj <= 143;
}

Result<int> open_serial_fd(const std::string& path, int baud) {
  if (!termios_speed(baud)) {
    return Error{path + ": baud rate " + std::to_string(baud) + " is not supported"};
  }
  if (is_pseudo_terminal(path)) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return Error{path + ": " + std::strerror(errno)};
    if (auto ok = make_raw(fd, baud, path); !ok) {
      ::close(fd);
      return ok.error();
    }
    drop_waiting_input(fd);
    return fd;
  }
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) return Error{sp_error(path)};
  auto fail = [&](const std::string& what) {
    Error e{sp_error(path + ": " + what)};
    sp_close(port);
    sp_free_port(port);
    return e;
  };
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    Error e{sp_error(path + ": open")};
    sp_free_port(port);
    return e;
  }
  if (sp_set_baudrate(port, baud) != SP_OK) return fail("baud rate");
  if (sp_set_bits(port, 8) != SP_OK) return fail("data bits");
  if (sp_set_parity(port, SP_PARITY_NONE) != SP_OK) return fail("parity");
  if (sp_set_stopbits(port, 1) != SP_OK) return fail("stop bits");
  if (sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK) return fail("flow control");
  int handle = -1;
  if (sp_get_port_handle(port, &handle) != SP_OK) return fail("handle");
  // Keep our own descriptor: the port's settings stay on the device, libserialport's
  // structure goes.
  const int fd = ::fcntl(handle, F_DUPFD_CLOEXEC, 0);
  sp_close(port);
  sp_free_port(port);
  if (fd < 0) return Error{path + ": dup: " + std::strerror(errno)};
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    ::close(fd);
    return Error{path + ": fcntl: " + std::strerror(errno)};
  }
  // libserialport leaves VMIN 0, which reads as end of stream on the Asio loop (see make_raw).
  termios tio{};
  if (tcgetattr(fd, &tio) == 0) {
    tio.c_cc[VMIN] = 1;
    tio.c_cc[VTIME] = 0;
    tcsetattr(fd, TCSANOW, &tio);
  }
  drop_waiting_input(fd);
  return fd;
}

}  // namespace calstand::drivers
