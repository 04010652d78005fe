#include "drivers/chunk_stamper.hpp"

#include <algorithm>

namespace calstand::drivers {

void ChunkStamper::stamp(int64_t read_t_ns, double rate_hz) {
  const auto n = static_cast<int64_t>(pending_.size());
  if (n == 0) return;
  int64_t step_ns = rate_hz > 0 ? static_cast<int64_t>(1e9 / rate_hz) : 1;
  if (last_t_ns_ > 0 && read_t_ns > last_t_ns_)
    step_ns = std::min(step_ns, (read_t_ns - last_t_ns_) / n);
  step_ns = std::max<int64_t>(step_ns, 1);
  for (int64_t k = 0; k < n; ++k)
    pending_[static_cast<size_t>(k)].t_ns = read_t_ns - (n - 1 - k) * step_ns;
  last_t_ns_ = read_t_ns;
}

}  // namespace calstand::drivers
