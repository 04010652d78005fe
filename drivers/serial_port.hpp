#pragma once
// Serial ports: resolution of `usb:VID:PID[:SERIAL]` device names over the enumeration of
// serial_port_list/ (which `standctl ports` shares), and opening a port as a raw byte stream (8N1,
// no flow control, at a baud rate).
//
// libserialport does the enumeration (USB VID:PID, serial number, description) and opens real
// ports. It refuses pseudo-terminals (it wants a /sys/class/tty entry and TIOCMGET), so a pty
// (a Unix98 slave, /dev/pts/N, or a symlink to one, as socat and sim_stand create) is opened
// with plain termios. Either way the caller gets one non-blocking file descriptor, so the
// production read path (Asio posix::stream_descriptor) is the same for tests and hardware.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "drivers/serial_port_list/serial_port_list.hpp"

namespace calstand::drivers {

struct UsbDeviceName {
  uint16_t vid = 0, pid = 0;
  std::optional<std::string> serial;
};

// "usb:0403:6001" or "usb:0403:6001:A12345" (hex VID/PID); nullopt for a name that does not
// start with "usb:"; an error for one that starts with it but is malformed.
Result<std::optional<UsbDeviceName>> parse_usb_device_name(std::string_view device);

// The one port among `ports` matching `name`; an error naming what was found when none or
// several match (several without a serial: give the serial).
Result<std::string> match_usb_port(const UsbDeviceName& name, const std::vector<PortInfo>& ports);

// A path stays a path; usb:… is resolved through list_serial_ports().
Result<std::string> resolve_device(const std::string& device);

// True for a pseudo-terminal slave (after following symlinks).
bool is_pseudo_terminal(const std::string& path);

// Opens `path` raw at `baud`, 8 data bits, no parity, 1 stop bit, no flow control, non-blocking,
// and drops what waited in the line: tcflush(TCIFLUSH), then a first non-blocking read whose
// bytes are discarded. The fd belongs to the caller.
Result<int> open_serial_fd(const std::string& path, int baud);

// The termios speed constant for a baud rate; nullopt for a rate termios cannot set.
std::optional<unsigned> termios_speed(int baud);

}  // namespace calstand::drivers
