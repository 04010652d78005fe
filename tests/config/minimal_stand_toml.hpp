#pragma once
// The smallest valid standd.toml (one axis, a serial IMU): config tests append or replace lines
// to break it.

namespace calstand::config::test {

inline constexpr const char* kMinimalStandToml = R"([site]
latitude_deg = 45.0

[table]
transport = "modbus-tcp"

[[table.axis]]
name = "yaw"
axis = [0, 0, 1]
target = {register = 0, type = "int32"}
encoder = {register = 0, type = "int32"}
command = {register = 4}
status = {register = 2, in_position_bit = 0, fault_bit = 1}

[imu]
transport = "serial"
device = "usb:0403:6015:A123"

[imu.serial_frame]
sync = "AA55"
length = 15
checksum = "xor8"
field = [{quantity = "acc_x", offset = 2, type = "int16"},
         {quantity = "acc_y", offset = 4, type = "int16"},
         {quantity = "acc_z", offset = 6, type = "int16"},
         {quantity = "gyro_x", offset = 8, type = "int16"},
         {quantity = "gyro_y", offset = 10, type = "int16"},
         {quantity = "gyro_z", offset = 12, type = "int16", scale = 0.001}]
)";

}  // namespace calstand::config::test
