#include "tools/standcal/heap.hpp"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace calstand::standcal {
namespace {

// Holds the heap below the first huge-page boundary for the rest of the run (reserve_heap).
void* heap_spacer = nullptr;

}  // namespace

void reserve_heap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_POPULATE_WRITE) && \
    defined(MADV_HUGEPAGE)
  constexpr int kNoSeparateMaps = 1 << 30;  // M_MMAP_THRESHOLD, bytes
  ::mallopt(M_MMAP_THRESHOLD, kNoSeparateMaps);
  ::mallopt(M_TRIM_THRESHOLD, kNoSeparateMaps);
  // x86-64's PMD size; elsewhere the block is just populated (the check below fails or the
  // kernel gives small pages).
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const std::uintptr_t huge_bytes = (bytes + kHuge - 1) / kHuge * kHuge;
  // The heap's free top, from which malloc carves an allocation that no free chunk holds. The
  // spacer takes it up to a huge-page boundary (at least 64 KB, more than any chunk freed so
  // far), so that the block and then the command's allocations start there.
  const auto top_end = reinterpret_cast<std::uintptr_t>(::sbrk(0));
  const std::uintptr_t top = top_end - ::mallinfo2().keepcost;
  const std::uintptr_t boundary = (top + (64u << 10) + kHuge - 1) / kHuge * kHuge;
  if (heap_spacer == nullptr) heap_spacer = std::malloc(boundary - top - 64);
  void* block = std::malloc(huge_bytes + page);
  if (block == nullptr) return;
  const auto start = reinterpret_cast<std::uintptr_t>(block);
  // madvise takes page-aligned addresses computed as integers.
  if (start <= boundary && start + page > boundary) {
    // NOLINTNEXTLINE(performance-no-int-to-ptr)
    ::madvise(reinterpret_cast<void*>(boundary), huge_bytes, MADV_HUGEPAGE);
    // Only the bytes asked for: with huge pages their first fault brings in the whole 2 MB,
    // without them (THP "never") no more 4 KB pages than those.
    // NOLINTNEXTLINE(performance-no-int-to-ptr)
    ::madvise(reinterpret_cast<void*>(boundary), (bytes + page - 1) / page * page,
              MADV_POPULATE_WRITE);
  } else {  // the heap did not take the spacer as planned: small pages, populated
    const std::uintptr_t a = (start + page - 1) / page * page;
    const std::uintptr_t b = (start + bytes) / page * page;
    // NOLINTNEXTLINE(performance-no-int-to-ptr)
    if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
  }
  std::free(block);
#else
  (void)bytes;
#endif
}

}  // namespace calstand::standcal
