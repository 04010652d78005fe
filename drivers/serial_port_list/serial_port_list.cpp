#include "drivers/serial_port_list/serial_port_list.hpp"

#include <libserialport.h>

namespace calstand::drivers {

namespace {

std::string text(const char* s) { return s ? std::string(s) : std::string(); }

std::string transport_name(sp_transport t) {
  switch (t) {
    case SP_TRANSPORT_USB:
      return "usb";
    case SP_TRANSPORT_NATIVE:
      return "native";
    case SP_TRANSPORT_BLUETOOTH:
      return "bluetooth";
  }
  return "unknown";
}

}  // namespace

Result<std::vector<PortInfo>> list_serial_ports() {
  sp_port** ports = nullptr;
  if (const sp_return r = sp_list_ports(&ports); r != SP_OK) {
    // Only SP_ERR_FAIL sets the OS error message; the others are libserialport's own codes.
    char* msg = sp_last_error_message();
    const std::string m =
        r == SP_ERR_FAIL ? text(msg) : "error " + std::to_string(static_cast<int>(r));
    sp_free_error_message(msg);
    return Error{"cannot list serial ports: " + m};
  }
  std::vector<PortInfo> out;
  for (sp_port** p = ports; *p; ++p) {
    PortInfo info;
    info.path = text(sp_get_port_name(*p));
    info.description = text(sp_get_port_description(*p));
    info.transport = transport_name(sp_get_port_transport(*p));
    if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
      int vid = 0;
      int pid = 0;
      if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
        info.usb_vid = static_cast<uint16_t>(vid);
        info.usb_pid = static_cast<uint16_t>(pid);
      }
      info.usb_serial = text(sp_get_port_usb_serial(*p));
      info.usb_manufacturer = text(sp_get_port_usb_manufacturer(*p));
      info.usb_product = text(sp_get_port_usb_product(*p));
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return out;
}

}  // namespace calstand::drivers
