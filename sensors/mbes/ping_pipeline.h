#pragma once
/// @file
/// Pings traced while the vehicle flies on: the run loop integrates the dynamics and samples the
/// navigation sensors in order on its own thread, while the multibeam pings it has already started
/// (`MbesModel::BeginPing`, the sequential part) are traced on worker threads. A ping depends only on its
/// request, the model and the scene, so pings may be traced in any order and on any thread; the pipeline
/// hands the outputs back strictly in submission order, so the records are identical to calling
/// `MbesModel::Sample` ping after ping, at any thread count.
///
/// Threads: with `threads` = T, T − 1 background workers plus the caller. The caller traces the oldest
/// waiting ping itself whenever more than `max_pending` wait (this bounds memory and keeps the caller's
/// core busy when the dynamics are cheaper than the pings), and while it waits in `Finish`. T = 1 traces
/// each ping inside `Submit`. Each thread traces a whole ping with its own `MbesModel::Workspace`
/// (the beams of one ping in the same blocks as `Sample`), so no fork-join per ping.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "render/ray_scene.h"
#include "sensors/mbes/mbes.h"

namespace seatwin::sensors::mbes {

/// One traced ping with its counters.
struct TracedPing {
  MbesOutput output;
  MbesPingStats stats;
};

class PingPipeline {
 public:
  /// `model` and `scene` must outlive the pipeline and not change while it runs.
  /// `max_pending` 0 picks 4·threads.
  /// @pre threads ≥ 1
  PingPipeline(const MbesModel& model, const render::RayScene& scene, int threads, std::size_t max_pending = 0);
  /// Stops the workers (pings not yet taken are dropped).
  ~PingPipeline();
  PingPipeline(const PingPipeline&) = delete;
  PingPipeline& operator=(const PingPipeline&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Queues one ping (requests in ping order); may trace a waiting ping on the calling thread. A failure
  /// while tracing (on any thread) is kept for `TakeReady` / `Finish` to throw.
  void Submit(const MbesPingRequest& request);

  /// Moves the pings finished so far that follow every earlier one to the back of `out`, in submission
  /// order; does not wait.
  /// @throws the first exception met while tracing any ping (the pipeline is then unusable: every later
  /// call throws it again).
  void TakeReady(std::vector<TracedPing>* out);

  /// Traces or waits for every submitted ping, then `TakeReady`.
  void Finish(std::vector<TracedPing>* out);

 private:
  enum class SlotState { kWaiting, kRunning, kDone };
  struct Slot {
    MbesPingRequest request;
    SlotState state = SlotState::kWaiting;
    TracedPing result;
  };
  // traces the oldest waiting ping with `workspace`; called and returns with `lock` held
  void TraceOne(std::unique_lock<std::mutex>& lock, MbesModel::Workspace* workspace);
  void WorkerLoop(std::size_t worker);
  bool HasWaiting() const { return next_claim_ < first_seq_ + slots_.size(); }

  const MbesModel& model_;
  const render::RayScene& scene_;
  std::size_t max_pending_;
  std::mutex mutex_;
  std::condition_variable work_, done_;
  std::deque<Slot> slots_;        // submitted and not yet taken, in order
  std::uint64_t first_seq_ = 0;   // sequence number of slots_.front()
  std::uint64_t next_claim_ = 0;  // sequence number of the oldest waiting slot
  bool stop_ = false;
  std::exception_ptr error_;
  MbesModel::Workspace caller_workspace_;
  std::vector<MbesModel::Workspace> worker_workspaces_;
  std::vector<std::thread> workers_;
};

}  // namespace seatwin::sensors::mbes
