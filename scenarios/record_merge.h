#pragma once
/// @file
/// The merge order of a run's measurement streams, kept online: records of several streams arrive while
/// sensing goes on (each stream in its own index order, pings later than the navigation records of the
/// same time because they are traced on pool threads), and the estimators must see them in exactly the
/// order a sort of the whole dataset by the key (t_ns, kind, index) gives (thesis Ch.2 §2.1: the DR filter
/// consumes every record in time order; equal times in kind order, sim::RecordKind: AHRS, depth, DVL, USBL,
/// GPS, ping, laser stripes).
///
/// Watermark: each stream k carries a lower bound W_k on the time stamp of every record it has not yet
/// pushed (`Advance`), or is closed (`Close`: no more records). A pushed record r = (t, kind, index) is
/// released when r is the smallest pending key and r < (W_k, k, n_k) for every open stream k, n_k being the
/// number of records k has pushed (the index of its next record). Then no record that can still appear
/// sorts before r, so the released sequence is the sorted order of all records, for any legal arrival
/// order (streams need not be time-monotone: the pending keys are a heap, and W_k bounds only the future).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::scenarios {

/// The streams, in their order for equal time stamps: the kinds of the closed record set (sim/records.h).
using sim::kRecordKinds;
using sim::RecordKind;

/// One record of the merged stream: its time stamp, stream and index within the stream.
struct RecordKey {
  sim::TimeNs t_ns = 0;
  RecordKind kind = RecordKind::kAhrs;
  std::size_t index = 0;
  friend bool operator<(const RecordKey& a, const RecordKey& b) {
    if (a.t_ns != b.t_ns) return a.t_ns < b.t_ns;
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.index < b.index;
  }
  friend bool operator==(const RecordKey&, const RecordKey&) = default;
};

using sim::kNeverNs;

class RecordMerger {
 public:
  /// Declares the next record of `kind` (index = records of `kind` pushed so far) and returns its key.
  /// @pre the stream is open and t_ns ≥ its bound (a record below its own bound is a producer bug).
  RecordKey Push(RecordKind kind, sim::TimeNs t_ns);

  /// Every record of `kind` pushed from now on has t ≥ t_min_ns (bounds only rise: a lower one is ignored).
  void Advance(RecordKind kind, sim::TimeNs t_min_ns);

  /// No more records of `kind`.
  void Close(RecordKind kind) { Advance(kind, kNeverNs); }
  void CloseAll();

  /// The next record in merge order, once nothing earlier can still appear; false if none is releasable now.
  bool Pop(RecordKey* key);

  /// Records pushed and not yet released.
  std::size_t pending() const { return heap_.size(); }
  /// Records of `kind` pushed so far.
  std::size_t pushed(RecordKind kind) const { return next_index_[static_cast<std::size_t>(kind)]; }
  bool all_closed() const;

 private:
  struct Later {
    bool operator()(const RecordKey& a, const RecordKey& b) const { return b < a; }
  };
  std::priority_queue<RecordKey, std::vector<RecordKey>, Later> heap_;
  std::array<sim::TimeNs, kRecordKinds> bound_ns_ = MinBounds();

  static std::array<sim::TimeNs, kRecordKinds> MinBounds() {
    std::array<sim::TimeNs, kRecordKinds> b;
    b.fill(std::numeric_limits<sim::TimeNs>::min());
    return b;
  }
  std::array<std::size_t, kRecordKinds> next_index_{};
};

}  // namespace seatwin::scenarios
