#pragma once
// Pre-faulting the heap a command is about to use, in one system call.
//
// A `standcal solve` of 1,000 positions touches about 0.85 MB of heap once (positions, rows,
// Jacobians); with 4 KB pages that is ~200 page faults, and a fault costs 5–15 µs on this kind
// of VM (page-table isolation, a paravirtualised MMU) — more than the whole solve's arithmetic.
// Populating the same pages with madvise(MADV_POPULATE_WRITE) costs ~1 µs a page. So the heap
// is grown once by `bytes`, those pages are populated, and the block is freed back to the top
// of the heap, where the command's allocations then come from. Every allocation is served
// from that one heap (none from a separate mmap) and it is never trimmed while the process
// runs. A hint only: where the call is not available nothing changes but the speed.
#include <cstddef>

namespace calstand::standcal {

void reserve_heap(std::size_t bytes);

}  // namespace calstand::standcal
