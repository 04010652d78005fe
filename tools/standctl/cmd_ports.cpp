#include <cstdio>

#include "common/safe_text.hpp"
#include "drivers/serial_port_list/serial_port_list.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

int cmd_ports(Ctx& c) {
  const auto ports = drivers::list_serial_ports();
  if (!ports) return fail(c, ports.error().message);
  if (c.o.json) {
    json a = json::array();
    for (const auto& p : *ports) {
      json j{{"path", p.path}, {"description", p.description}, {"transport", p.transport}};
      if (p.usb_vid) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%04x:%04x", *p.usb_vid, p.usb_pid.value_or(0));
        j["usb"] = {{"vid_pid", buf},
                    {"serial", p.usb_serial},
                    {"manufacturer", p.usb_manufacturer},
                    {"product", p.usb_product}};
      }
      a.push_back(std::move(j));
    }
    c.out << terminal_safe_dump(a, 2) << "\n";
    return 0;
  }
  TextTable t({"PORT", "VID:PID", "SERIAL", "DESCRIPTION"});
  for (const auto& p : *ports) {
    std::string vp = "-";
    if (p.usb_vid) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%04x:%04x", *p.usb_vid, p.usb_pid.value_or(0));
      vp = buf;
    }
    t.add({p.path, vp, p.usb_serial.empty() ? "-" : p.usb_serial,
           p.description.empty() ? "-" : p.description});
  }
  if (t.empty())
    c.out << "no serial ports\n";
  else
    c.out << t.str();
  return 0;
}

}  // namespace calstand::standctl
