#include "tools/standcal/heap.hpp"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace calstand::standcal {

void reserve_heap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_POPULATE_WRITE)
  constexpr int kNoSeparateMaps = 1 << 30;  // M_MMAP_THRESHOLD, bytes
  ::mallopt(M_MMAP_THRESHOLD, kNoSeparateMaps);
  ::mallopt(M_TRIM_THRESHOLD, kNoSeparateMaps);
  void* block = std::malloc(bytes);
  if (block == nullptr) return;
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t a = (begin + page - 1) / page * page;
  const std::uintptr_t b = (begin + bytes) / page * page;
  // madvise takes the page-aligned address computed as an integer.
  // NOLINTNEXTLINE(performance-no-int-to-ptr)
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
  std::free(block);
#else
  (void)bytes;
#endif
}

}  // namespace calstand::standcal
