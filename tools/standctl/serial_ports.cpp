#include "tools/standctl/serial_ports.hpp"

#include <libserialport.h>

namespace calstand::standctl {

namespace {
std::string text(const char* s) { return s ? std::string(s) : std::string(); }
}  // namespace

Result<std::vector<SerialPortInfo>> list_serial_ports() {
  sp_port** ports = nullptr;
  if (const sp_return r = sp_list_ports(&ports); r != SP_OK) {
    char* msg = sp_last_error_message();
    std::string m = r == SP_ERR_FAIL ? text(msg) : "error " + std::to_string(static_cast<int>(r));
    sp_free_error_message(msg);
    return Error{"cannot list serial ports: " + m};
  }
  std::vector<SerialPortInfo> out;
  for (sp_port** p = ports; *p; ++p) {
    SerialPortInfo info;
    info.path = text(sp_get_port_name(*p));
    info.description = text(sp_get_port_description(*p));
    switch (sp_get_port_transport(*p)) {
      case SP_TRANSPORT_USB: {
        info.transport = "usb";
        int vid = 0;
        int pid = 0;
        if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
          info.usb_vid = static_cast<std::uint16_t>(vid);
          info.usb_pid = static_cast<std::uint16_t>(pid);
        }
        info.usb_serial = text(sp_get_port_usb_serial(*p));
        info.usb_manufacturer = text(sp_get_port_usb_manufacturer(*p));
        info.usb_product = text(sp_get_port_usb_product(*p));
        break;
      }
      case SP_TRANSPORT_NATIVE: info.transport = "native"; break;
      case SP_TRANSPORT_BLUETOOTH: info.transport = "bluetooth"; break;
      default: info.transport = "unknown"; break;
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return out;
}

}  // namespace calstand::standctl
