#pragma once
// A number as an error message shows it: iostream's default form (%g, 6 significant digits:
// 2000, 0.5, 1e-07), short and the same in every "… does not fit …" or "… exceeds …" message.

#include <string>

namespace calstand {

std::string message_number(double v);

}  // namespace calstand
