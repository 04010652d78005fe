#include "storage/pending_writes.hpp"

#include "common/durable_file.hpp"

namespace calstand::daemon {

Result<void> PendingWrites::retry(SessionStore& store) {
  Result<void> first = success();
  for (auto it = files_.begin(); it != files_.end();) {
    auto ok = write_file_durably(it->first, it->second);
    if (ok) {
      it = files_.erase(it);
      continue;
    }
    if (first) first = ok;
    ++it;
  }
  for (auto it = rows_.begin(); it != rows_.end();) {
    const Row& r = it->second;
    auto ok = r.lab_message ? store.upsert(r.row, *r.lab_message) : store.upsert(r.row);
    if (ok) {
      it = rows_.erase(it);
      continue;
    }
    if (first) first = ok;
    ++it;
  }
  return first;
}

}  // namespace calstand::daemon
