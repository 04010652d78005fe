// libFuzzer: arbitrary text into the DBC parser and the name mapping. Bad input must end in a
// LocatedError (with a line inside the text), never a crash or another exception; every
// signal mapped must pass validate_signal and extract from any frame.
#include <algorithm>
#include <cstdlib>
#include <string>

#include "common/located_error.hpp"
#include "protocol/can_signal.hpp"
#include "protocol/dbc.hpp"

using namespace calstand::protocol;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  try {
    const DbcFile f = parse_dbc(text, "fuzz.dbc");
    const auto sigs = dbc_signals(f, "fuzz.dbc");
    CanFrame frame;
    for (size_t i = 0; i < 8 && i < size; ++i) frame.data[i] = data[i];
    frame.dlc = 8;
    for (const CanSignalSpec& s : sigs) {
      if (!validate_signal(s).ok()) std::abort();
      volatile double v = extract_signal(frame, s);
      (void)v;
    }
  } catch (const calstand::LocatedError& e) {
    if (e.line() < 1 || e.line() > lines) std::abort();
  }
  return 0;
}
