#pragma once
/// @file
/// A minimal fork-join loop over an index range with an explicit thread count (no process-wide pool or
/// TBB settings). Work is handed out in blocks through an atomic counter; callers must make each block's
/// result independent of which thread runs it (the multibeam keeps per-beam randomness in per-beam
/// counter-based streams), so results do not depend on the thread count.

#include <cstddef>
#include <functional>

namespace seatwin::sensors::mbes {

/// Calls `body(worker, begin, end)` for consecutive blocks [begin, end) of [0, count) of at most
/// `block` items, on `threads` threads (the calling thread is worker 0; threads ≤ 1 runs inline).
/// `worker` ∈ [0, threads) identifies per-thread scratch space. @pre block ≥ 1
void ParallelFor(int threads, std::size_t count, std::size_t block,
                 const std::function<void(int worker, std::size_t begin, std::size_t end)>& body);

}  // namespace seatwin::sensors::mbes
