#pragma once
// Pre-faulting the heap a command is about to use, as transparent huge pages where possible.
//
// A `standcal solve` of 1,000 positions touches about 0.85 MB of heap once (positions, rows,
// Jacobians). On this kind of VM (a paravirtualised MMU) a 4 KB page costs 5–15 µs as a
// fault; populated ahead with madvise(MADV_POPULATE_WRITE) it costs ~0.5 µs there and ~4 µs
// more at its first touch (964 KB: 0.1 ms to populate, then 1.0 ms to write once, measured),
// while one 2 MB huge page is populated in ~0.1 ms and then touched at no extra cost. So the
// heap's free top is first taken up to the next 2 MB boundary by a spacer that is never freed,
// the next `bytes` past it are asked to be huge pages (2 MB each) and populated, and
// that block is freed back to the top of the heap, where the command's allocations then come
// from. Every allocation is served from that one heap (none from a separate mmap) and it is
// never trimmed while the process runs. A hint only: where huge pages are not available the
// block is populated in 4 KB pages, and where the calls are not, nothing changes but the speed.
#include <cstddef>

namespace calstand::standcal {

void reserve_heap(std::size_t bytes);

}  // namespace calstand::standcal
