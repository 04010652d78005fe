#pragma once
// The serial ports of this machine, as libserialport enumerates them: path, transport, USB
// VID:PID, serial number, manufacturer/product and its one-line description. One small
// library (calstand_serial_port_list) shared by standd (usb:VID:PID device names,
// drivers/serial_port.hpp) and `standctl ports`, which must not link the drivers and their
// Modbus/CAN dependencies.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace calstand::drivers {

struct PortInfo {
  std::string path;         // /dev/ttyUSB0
  std::string description;  // libserialport's one-line description
  std::string transport;    // "usb", "native", "bluetooth"; "unknown" for one libserialport adds
  std::optional<uint16_t> usb_vid, usb_pid;
  std::string usb_serial, usb_manufacturer, usb_product;
};

Result<std::vector<PortInfo>> list_serial_ports();

}  // namespace calstand::drivers
