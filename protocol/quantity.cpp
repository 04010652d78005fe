#include "protocol/quantity.hpp"

#include <array>

namespace calstand::protocol {

namespace {
constexpr std::array<std::string_view, kQuantityCount> kNames = {
    "acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "temperature", "counter"};
}  // namespace

std::string_view to_string(Quantity q) {
  const auto i = static_cast<size_t>(q);
  return i < kNames.size() ? kNames[i] : std::string_view("unknown");
}

std::optional<Quantity> quantity_from_string(std::string_view name) {
  for (size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<Quantity>(i);
  }
  return std::nullopt;
}

}  // namespace calstand::protocol
