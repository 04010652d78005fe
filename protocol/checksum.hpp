#pragma once
// Frame checksums of the binary serial IMU protocol ([imu.serial_frame] checksum
// (docs/configuration.md)).
//   xor8  — XOR of all bytes;
//   sum8  — sum of all bytes modulo 256;
//   crc16-ccitt-false — CRC-16, polynomial 0x1021, init 0xFFFF, not reflected, xorout 0
//                       (check value of "123456789" is 0x29B1).

#include <cstddef>
#include <cstdint>
#include <span>

namespace calstand::protocol {

uint8_t checksum_xor8(std::span<const uint8_t> bytes);
uint8_t checksum_sum8(std::span<const uint8_t> bytes);
uint16_t crc16_ccitt_false(std::span<const uint8_t> bytes);

}  // namespace calstand::protocol
