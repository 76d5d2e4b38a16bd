#include "scenarios/record_merge.h"

#include <algorithm>

#include "sim/assert.h"

namespace seatwin::scenarios {

RecordKey RecordMerger::Push(RecordKind kind, sim::TimeNs t_ns) {
  const auto k = static_cast<std::size_t>(kind);
  SEATWIN_DEMAND(bound_ns_[k] != kNeverNs && t_ns >= bound_ns_[k]);
  const RecordKey key{t_ns, kind, next_index_[k]++};
  heap_.push(key);
  return key;
}

void RecordMerger::Advance(RecordKind kind, sim::TimeNs t_min_ns) {
  auto& b = bound_ns_[static_cast<std::size_t>(kind)];
  b = std::max(b, t_min_ns);
}

void RecordMerger::CloseAll() {
  for (std::size_t k = 0; k < kRecordKinds; ++k) Close(static_cast<RecordKind>(k));
}

bool RecordMerger::all_closed() const {
  return std::all_of(bound_ns_.begin(), bound_ns_.end(), [](sim::TimeNs b) { return b == kNeverNs; });
}

bool RecordMerger::Pop(RecordKey* key) {
  if (heap_.empty()) return false;
  const RecordKey& top = heap_.top();
  // the smallest key any open stream can still push: (bound, kind, next index)
  for (std::size_t k = 0; k < kRecordKinds; ++k) {
    if (bound_ns_[k] == kNeverNs) continue;
    const RecordKey next{bound_ns_[k], static_cast<RecordKind>(k), next_index_[k]};
    if (!(top < next)) return false;
  }
  *key = top;
  heap_.pop();
  return true;
}

}  // namespace seatwin::scenarios
