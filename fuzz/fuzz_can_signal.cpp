// libFuzzer: signal specs and frames from bytes. For every spec validate_signal accepts,
// insert(extract(frame)) must leave the frame unchanged (the codec is a bijection on the
// signal's bits) and extraction must stay within the 8 bytes (ASan checks that).
#include <cstdlib>
#include <cstring>

#include "protocol/can_signal.hpp"

using namespace calstand::protocol;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 11) return 0;
  CanSignalSpec s;
  s.start_bit = data[0];
  s.length = data[1];
  s.byte_order = (data[2] & 1) ? ByteOrder::big : ByteOrder::little;
  s.is_signed = data[2] & 2;
  s.scale = (data[2] & 4) ? 1.0 : 0.25;
  CanFrame f;
  f.dlc = 8;
  std::memcpy(f.data.data(), data + 3, 8);
  if (!validate_signal(s).ok()) return 0;
  if (s.length > 52) return 0;  // beyond a double's exact integers the round trip rounds
  const CanFrame before = f;
  insert_signal(f, s, extract_signal(f, s));
  if (!(f == before)) std::abort();
  return 0;
}
