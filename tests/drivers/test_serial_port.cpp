// usb:VID:PID[:SERIAL] names, their resolution against an enumeration, and pty detection.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "drivers/serial_port.hpp"
#include "pty_helpers.hpp"

namespace calstand::drivers {
namespace {

PortInfo usb(const std::string& path, uint16_t vid, uint16_t pid, const std::string& serial) {
  PortInfo p;
  p.path = path;
  p.transport = "usb";
  p.usb_vid = vid;
  p.usb_pid = pid;
  p.usb_serial = serial;
  return p;
}

TEST(SerialPort, ParsesUsbDeviceNames) {
  auto a = parse_usb_device_name("usb:0403:6001");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->has_value());
  EXPECT_EQ((*a)->vid, 0x0403);
  EXPECT_EQ((*a)->pid, 0x6001);
  EXPECT_FALSE((*a)->serial);
  auto b = parse_usb_device_name("usb:AD50:60c4:FT4XK2QZ");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ((*b)->vid, 0xAD50);
  EXPECT_EQ((*b)->serial, "FT4XK2QZ");
  auto path = parse_usb_device_name("/dev/ttyUSB0");
  ASSERT_TRUE(path.ok());
  EXPECT_FALSE(path->has_value());
  for (const char* bad : {"usb:", "usb:0403", "usb:04030:6001", "usb:xyz:6001", "usb:0403:6001:"}) {
    auto r = parse_usb_device_name(bad);
    EXPECT_FALSE(r.ok()) << bad;
  }
}

TEST(SerialPort, MatchesUsbPortsAndExplainsMisses) {
  const std::vector<PortInfo> ports = {usb("/dev/ttyUSB0", 0x0403, 0x6001, "A1"),
                                       usb("/dev/ttyUSB1", 0x0403, 0x6001, "B2"),
                                       usb("/dev/ttyACM0", 0xad50, 0x60c4, "")};
  auto one = match_usb_port({0xad50, 0x60c4, std::nullopt}, ports);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(*one, "/dev/ttyACM0");
  auto by_serial = match_usb_port({0x0403, 0x6001, std::string("B2")}, ports);
  ASSERT_TRUE(by_serial.ok());
  EXPECT_EQ(*by_serial, "/dev/ttyUSB1");
  auto two = match_usb_port({0x0403, 0x6001, std::nullopt}, ports);
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.error().message.find("add the serial number"), std::string::npos)
      << two.error().message;
  auto none = match_usb_port({0x1234, 0x5678, std::nullopt}, ports);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("usb:1234:5678"), std::string::npos) << none.error().message;
  EXPECT_NE(none.error().message.find("/dev/ttyUSB0 (usb:0403:6001:A1)"), std::string::npos)
      << none.error().message;
}

TEST(SerialPort, DetectsPtysAndOpensThemRaw) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  EXPECT_TRUE(is_pseudo_terminal(pty.slave_path()));
  EXPECT_FALSE(is_pseudo_terminal("/dev/null"));
  EXPECT_FALSE(is_pseudo_terminal("/nonexistent"));
  // Through a symlink, as socat and sim_stand make them.
  const auto link =
      std::filesystem::temp_directory_path() / ("calstand-ptylink-" + std::to_string(::getpid()));
  std::filesystem::create_symlink(pty.slave_path(), link);
  EXPECT_TRUE(is_pseudo_terminal(link.string()));
  auto fd = open_serial_fd(link.string(), 921600);
  ASSERT_TRUE(fd.ok()) << fd.error().message;
  termios tio{};
  ASSERT_EQ(tcgetattr(*fd, &tio), 0);
  EXPECT_EQ(cfgetispeed(&tio), static_cast<speed_t>(B921600));
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0u);  // raw
  EXPECT_EQ(tio.c_cc[VMIN], 1);                  // VMIN 0 would read as EOF on the Asio loop
  ::close(*fd);
  std::filesystem::remove(link);
  EXPECT_FALSE(open_serial_fd(pty.slave_path(), 12345).ok());  // no such termios speed
}

TEST(SerialPort, EnumerationWorksWithoutUsbDevices) {
  auto ports = list_serial_ports();
  ASSERT_TRUE(ports.ok()) << ports.error().message;
  for (const PortInfo& p : *ports) EXPECT_FALSE(p.path.empty());
  // A usb: name that matches nothing here is an error that says so, not a crash.
  auto r = resolve_device("usb:ffff:fffe");
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace calstand::drivers
