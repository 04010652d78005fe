#include "drivers/socketcan_frame.hpp"

#include <linux/can/error.h>

#include <cstring>

namespace calstand::drivers {

std::optional<protocol::CanFrame> from_linux_frame(const can_frame& f) {
  if (f.can_id & CAN_ERR_FLAG) return std::nullopt;
  if (f.can_dlc > 8) return std::nullopt;
  protocol::CanFrame out;
  out.extended = (f.can_id & CAN_EFF_FLAG) != 0;
  out.rtr = (f.can_id & CAN_RTR_FLAG) != 0;
  out.id = f.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.dlc = f.can_dlc;
  if (!out.rtr) std::memcpy(out.data.data(), f.data, f.can_dlc);
  return out;
}

can_frame to_linux_frame(const protocol::CanFrame& f) {
  can_frame out{};
  out.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) out.can_id |= CAN_RTR_FLAG;
  out.can_dlc = f.dlc > 8 ? 8 : f.dlc;
  if (!f.rtr) std::memcpy(out.data, f.data.data(), out.can_dlc);
  return out;
}

std::optional<CanBusCondition> decode_error_frame(const can_frame& f) {
  if (!(f.can_id & CAN_ERR_FLAG)) return std::nullopt;
  CanBusCondition c;
  const uint32_t cls = f.can_id & CAN_ERR_MASK;
  c.bus_off = cls & CAN_ERR_BUSOFF;
  c.restarted = cls & CAN_ERR_RESTARTED;
  if (cls & CAN_ERR_CRTL) {
    const uint8_t d1 = f.data[1];
    c.error_passive = d1 & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE);
    c.error_warning = d1 & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING);
    c.rx_overflow = d1 & CAN_ERR_CRTL_RX_OVERFLOW;
  }
  c.other = cls & (CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_ACK |
                   CAN_ERR_BUSERROR);
  return c;
}

std::string CanBusCondition::describe() const {
  std::string s;
  auto add = [&](bool on, const char* what) {
    if (on) s += (s.empty() ? "" : ", ") + std::string(what);
  };
  add(bus_off, "bus-off");
  add(error_passive, "error-passive");
  add(error_warning, "error-warning");
  add(rx_overflow, "rx-overflow");
  add(restarted, "restarted");
  add(other, "bus error");
  return s.empty() ? "error frame" : s;
}

}  // namespace calstand::drivers
