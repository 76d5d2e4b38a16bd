#include "sensors/mbes/ping_pipeline.h"

#include "sim/assert.h"

namespace seatwin::sensors::mbes {

PingPipeline::PingPipeline(const MbesModel& model, const render::RayScene& scene, int threads, std::size_t max_pending)
    : model_(model), scene_(scene) {
  SEATWIN_DEMAND(threads >= 1);
  max_pending_ = max_pending > 0 ? max_pending : 4 * static_cast<std::size_t>(threads);
  worker_workspaces_.resize(static_cast<std::size_t>(threads - 1));
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (std::size_t w = 0; w + 1 < static_cast<std::size_t>(threads); ++w)
    workers_.emplace_back([this, w] { WorkerLoop(w); });
}

PingPipeline::~PingPipeline() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  work_.notify_all();
  for (auto& t : workers_) t.join();
}

void PingPipeline::TraceOne(std::unique_lock<std::mutex>& lock, MbesModel::Workspace* workspace) {
  // claim the oldest waiting slot (deque references stay valid while others push at the back)
  Slot& slot = slots_[static_cast<std::size_t>(next_claim_ - first_seq_)];
  ++next_claim_;
  slot.state = SlotState::kRunning;
  lock.unlock();
  TracedPing result;
  std::exception_ptr error;
  try {
    result.output = model_.TracePing(scene_, slot.request, workspace, &result.stats);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  slot.result = std::move(result);
  slot.state = SlotState::kDone;
  if (error && !error_) error_ = error;
  done_.notify_all();
}

void PingPipeline::WorkerLoop(std::size_t worker) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // sleep until a ping waits or the pipeline stops
    work_.wait(lock, [&] { return stop_ || HasWaiting(); });
    if (stop_) return;
    TraceOne(lock, &worker_workspaces_[worker]);
  }
}

void PingPipeline::Submit(const MbesPingRequest& request) {
  std::unique_lock<std::mutex> lock(mutex_);
  slots_.push_back(Slot{request, SlotState::kWaiting, {}});
  // no workers: trace it now
  if (workers_.empty()) {
    TraceOne(lock, &caller_workspace_);
    return;
  }
  work_.notify_one();
  // too many waiting: the caller traces the oldest itself
  while (first_seq_ + slots_.size() - next_claim_ > max_pending_) TraceOne(lock, &caller_workspace_);
}

void PingPipeline::TakeReady(std::vector<TracedPing>* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_) std::rethrow_exception(error_);
  // the finished prefix, in order
  while (!slots_.empty() && slots_.front().state == SlotState::kDone) {
    out->push_back(std::move(slots_.front().result));
    slots_.pop_front();
    ++first_seq_;
  }
}

void PingPipeline::Finish(std::vector<TracedPing>* out) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    // help with what still waits, then wait for the pings on other threads
    while (HasWaiting()) TraceOne(lock, &caller_workspace_);
    done_.wait(lock, [&] {
      for (const Slot& s : slots_)
        if (s.state != SlotState::kDone) return false;
      return true;
    });
  }
  TakeReady(out);
}

}  // namespace seatwin::sensors::mbes
