#pragma once
// The physical quantities an IMU stream carries ([[imu.signal]] quantity (docs/configuration.md)).

#include <optional>
#include <string_view>

namespace calstand::protocol {

enum class Quantity { acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z, temperature, counter };

inline constexpr int kQuantityCount = 8;

std::string_view to_string(Quantity q);
std::optional<Quantity> quantity_from_string(std::string_view name);

}  // namespace calstand::protocol
