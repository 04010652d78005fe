#pragma once
// Serial ports of this machine for `standctl ports`: path, USB VID:PID, serial number,
// manufacturer/product and libserialport's description. (drivers/serial_port.hpp offers the
// same for the daemon; standctl keeps its own small copy so that the client does not link
// the drivers and their Modbus/CAN dependencies.)

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace calstand::standctl {

struct SerialPortInfo {
  std::string path;
  std::string description;
  std::string transport;  // "usb", "native", "bluetooth", "unknown"
  std::optional<std::uint16_t> usb_vid;
  std::optional<std::uint16_t> usb_pid;
  std::string usb_serial;
  std::string usb_manufacturer;
  std::string usb_product;
};

Result<std::vector<SerialPortInfo>> list_serial_ports();

}  // namespace calstand::standctl
