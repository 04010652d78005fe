#include "drivers/make_drivers.hpp"

#include <stdexcept>

#include "config/can_signal_map.hpp"
#include "drivers/modbus_table.hpp"
#include "drivers/serial_imu.hpp"
#include "drivers/slcan_imu.hpp"
#include "drivers/socketcan_imu.hpp"

namespace calstand::drivers {

std::unique_ptr<TableDriver> make_table_driver(const config::TableConfig& config) {
  if (config.axes.empty()) throw std::invalid_argument("[table] has no [[table.axis]]");
  return std::make_unique<ModbusTable>(config);
}

std::unique_ptr<ImuSource> make_imu_source(const config::ImuConfig& config) {
  switch (config.transport) {
    case config::ImuTransport::slcan:
      return std::make_unique<SlcanImu>(config, config::can_signal_map(config));
    case config::ImuTransport::socketcan:
      return std::make_unique<SocketCanImu>(config, config::can_signal_map(config));
    case config::ImuTransport::serial:
      return std::make_unique<SerialImu>(config);
  }
  throw std::invalid_argument("unknown IMU transport");
}

}  // namespace calstand::drivers
