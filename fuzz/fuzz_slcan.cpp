// libFuzzer: arbitrary bytes into SlcanParser, split into reads at fuzzer-chosen points.
// Invariants checked (abort on violation): the buffer stays bounded; every frame it reports
// is valid and survives encode → parse unchanged; feeding byte by byte gives the same items.
#include <cstdlib>
#include <string>
#include <vector>

#include "protocol/slcan.hpp"

using namespace calstand::protocol;

namespace {

std::vector<SlcanItem> run(const uint8_t* data, size_t size, size_t chunk) {
  SlcanParser p;
  std::vector<SlcanItem> items;
  for (size_t i = 0; i < size; i += chunk) {
    const size_t n = std::min(chunk, size - i);
    p.feed(data + i, n);
    for (SlcanItem it = p.next(); it.kind != SlcanKind::need_more; it = p.next())
      items.push_back(it);
    if (p.buffered() > SlcanParser::kMaxLine + chunk + 1) std::abort();
  }
  return items;
}

bool same(const SlcanItem& a, const SlcanItem& b) {
  return a.kind == b.kind &&
         (a.kind != SlcanKind::frame || (a.frame == b.frame && a.timestamp_ms == b.timestamp_ms)) &&
         (a.kind != SlcanKind::status || a.status_flags == b.status_flags);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] % 64;
  const auto items = run(data + 1, size - 1, chunk);
  for (const SlcanItem& it : items) {
    if (it.kind != SlcanKind::frame) continue;
    const CanFrame& f = it.frame;
    if (f.dlc > 8 || f.id > (f.extended ? kCanExtendedIdMax : kCanStandardIdMax)) std::abort();
    if (it.timestamp_ms && *it.timestamp_ms >= kSlcanTimestampWrapMs) std::abort();
    SlcanParser again;
    again.feed(encode_slcan(f, it.timestamp_ms));
    const SlcanItem back = again.next();
    if (!same(back, it)) std::abort();
  }
  // Read boundaries must not matter.
  const auto bytewise = run(data + 1, size - 1, 1);
  if (bytewise.size() != items.size()) std::abort();
  for (size_t i = 0; i < items.size(); ++i) {
    if (!same(items[i], bytewise[i])) std::abort();
  }
  return 0;
}
