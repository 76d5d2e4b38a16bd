#pragma once
/// @file
/// The estimators of a run (dead reckoning, USBL-aided filter, submaps, pose-based EKF SLAM; see
/// scenarios/estimators.h) fed record by record while sensing goes on. Records of each stream arrive in
/// index order with a watermark per stream (`RecordMerger`), and are processed in the merge order of the
/// whole dataset, so the outputs are bit-identical to `RunEstimators` on the finished dataset (which is this
/// class fed from the dataset) for any legal arrival order and thread count.
///
/// Stages: `ProcessReleased` runs the cheap part (DR filters, submap builder, DR map: thesis Ch.2 §2.1–2.2)
/// on every releasable record; `StepSlam` adds one formed submap to the SLAM (Ch.2 §4), the expensive part.
/// The two may run on two threads (one calling Add/ProcessReleased/FinishDeadReckoning, the other
/// StepSlam/FinishSlam): the formed submaps are handed over under a lock, so a long registration never
/// holds the DR back. `FinishDeadReckoning` completes the DR side (trajectories, DR map) before the SLAM
/// tail, so it can be scored while the SLAM finishes.

#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "scenarios/estimators.h"
#include "scenarios/record_merge.h"
#include "sim/dataset.h"
#include "sim/records.h"
#include "slam/dr_ekf.h"
#include "slam/pose_slam.h"
#include "slam/submap.h"
#include "slam/usbl_aided.h"

namespace seatwin::scenarios {

/// Records handed from sensing to the estimators: the new records of every stream (each stream's in index
/// order; streams in any order) and each stream's watermark after them (every later record of stream k has
/// t ≥ t_min_ns[k]; kNeverNs: closed).
struct RecordBatch {
  std::vector<sim::Record> records;
  std::array<sim::TimeNs, kRecordKinds> t_min_ns{};
  std::size_t size() const { return records.size(); }
};

class OnlineEstimator {
 public:
  /// `calib`: what the vehicle believes (calib/nominal.json). `usbl_expected`: also run the USBL-aided
  /// filter; its trajectory is kept only if a fix arrives (as `RunEstimators` runs it only on a dataset with
  /// fixes). An invalid USBL-aided or SLAM configuration throws only once a fix or a submap needs it.
  /// @throws sim::InputError for an invalid dead-reckoning or submap configuration.
  OnlineEstimator(const sim::NominalCalibration& calib, const EstimatorConfig& config, bool usbl_expected);

  /// The next record of its stream (each stream in index order). The DR filters take AHRS, depth, DVL and
  /// USBL records, the submaps the pings; GPS fixes and laser stripes are merged and not used yet.
  /// @pre t ≥ the stream's watermark; a USBL fix only with usbl_expected.
  /// @throws sim::InputError for a fix when the USBL-aided configuration is invalid.
  void Add(sim::Record record);
  /// Every later record of `kind` has t ≥ t_min_ns (kNeverNs closes the stream).
  void Advance(RecordKind kind, sim::TimeNs t_min_ns) { merger_.Advance(kind, t_min_ns); }
  void CloseAll() { merger_.CloseAll(); }
  /// Adds the batch's records, then its watermarks.
  void Add(RecordBatch&& batch);

  /// Runs the DR filters and the submap builder on every record that can be released. Returns their count.
  std::size_t ProcessReleased();
  /// Submaps formed and not yet in the SLAM (callable from either thread).
  std::size_t slam_waiting() const;
  /// Adds the oldest waiting submap to the SLAM; false if none waits.
  bool StepSlam();

  /// Completes the DR side: every record processed, the last submap closed. Fields dr, usbl and dr_map of
  /// the returned outputs are final; later calls write the other fields only, so another thread may read
  /// these while `FinishSlam` runs. @pre every stream closed.
  const EstimatorOutputs& FinishDeadReckoning();
  /// Every waiting submap into the SLAM, then the submaps, corrected poses, per-ping poses and SLAM map.
  /// @pre FinishDeadReckoning returned (on this thread, or on the other one before a synchronisation).
  /// @throws sim::InputError for an invalid SLAM configuration.
  void FinishSlam();
  /// @pre FinishSlam.
  EstimatorOutputs TakeOutputs();

  std::size_t records_pending() const { return merger_.pending(); }

 private:
  // the payloads of one stream not yet released, from index `base` on
  template <class T>
  struct Buffer {
    std::deque<T> items;
    std::deque<bool> released;
    std::size_t base = 0;
    void Push(T item) {
      items.push_back(std::move(item));
      released.push_back(false);
    }
    // the record of `index`, to use once; the front is dropped as far as it is released
    T Take(std::size_t index) {
      const std::size_t i = index - base;
      T item = std::move(items[i]);
      released[i] = true;
      while (!released.empty() && released.front()) items.pop_front(), released.pop_front(), ++base;
      return item;
    }
  };
  void Process(const RecordKey& key);
  // one released record into the filters and the submap builder
  void Update(const sim::AhrsSample& s);
  void Update(const sim::DepthSample& s);
  void Update(const sim::DvlSample& s);
  void Update(const sim::UsblFix& f);
  void Update(const sim::GpsFix&) {}
  void Update(const sim::MbesPing& ping);
  void Update(const sim::LaserStripes&) {}
  void AddFormed(slam::Submap s);

  EstimatorConfig config_;
  slam::PoseSlamConfig slam_config_;
  slam::DeadReckoningEkf dr_;
  slam::SubmapBuilder builder_;
  std::optional<slam::UsblAidedFilter> aided_;
  std::exception_ptr usbl_error_;  // invalid USBL-aided configuration (thrown when a fix arrives)
  std::exception_ptr slam_error_;  // invalid SLAM configuration (thrown by FinishSlam)
  bool usbl_expected_ = false;
  bool usbl_seen_ = false;
  RecordMerger merger_;
  std::array<Buffer<sim::Record>, kRecordKinds> pending_;  // per stream
  std::optional<slam::PoseSlam> slam_;
  // submaps formed by the DR side, taken by the SLAM side in order (element addresses stay valid)
  mutable std::mutex formed_mutex_;
  std::deque<slam::Submap> formed_;
  std::size_t slam_added_ = 0;
  bool dr_finished_ = false, slam_finished_ = false;
  EstimatorOutputs out_;
};

/// What to do with the final dead-reckoning side of the outputs (fields dr, usbl, dr_map), e.g. score it.
using DeadReckoningTask = std::function<void(const EstimatorOutputs& dead_reckoning)>;

/// Runs an `OnlineEstimator` beside sensing: the one place where a run's estimation is concurrent (the
/// multibeam's tracing threads are the sensor's own: sensors/mbes/ping_pipeline.h). With `threaded`, two
/// threads besides the caller's:
///  - the DR thread takes the fed batches in order, runs the DR filters and the submap builder on every
///    releasable record (`ProcessReleased`), completes the DR side once the input ended, then runs the
///    `DeadReckoningTask` on it;
///  - the SLAM thread adds each formed submap to the SLAM as it forms (`StepSlam`), and completes the SLAM
///    side (`FinishSlam`) once the DR side is complete.
/// Without `threaded` the same steps run inline, in the same order per side, inside the calls.
///
/// Invariants (they make the outputs bit-identical to `RunEstimators` at any thread count):
///  1. hand-off caller → DR thread: batches are applied in the order fed, each stream's records in index
///     order with its watermark after them; the merger releases only records no later record can precede
///     (scenarios/record_merge.h), so the DR side sees the dataset's sorted order whatever the batching;
///  2. hand-off DR thread → SLAM thread: formed submaps are appended under `OnlineEstimator`'s lock and
///     taken in formation order; their addresses stay valid (a deque); the DR side never touches a submap
///     after handing it over, the SLAM side never writes the DR fields (dr, usbl, dr_map);
///  3. the SLAM side completes only after the DR side (every submap formed), and `Finish` returns only
///     after both and the DR task: no thread is left touching the outputs when they are moved out;
///  4. a failure on either thread (or in the task) stops both; `Finish` rethrows the first one.
/// All state shared between the three threads is below, behind `mutex_`; each side's own state is
/// `OnlineEstimator`'s, touched only by its thread.
class EstimatorWorker {
 public:
  explicit EstimatorWorker(std::unique_ptr<OnlineEstimator> estimator, bool threaded);
  /// Stops the threads (work not finished is dropped; a DR task already running is waited for).
  ~EstimatorWorker();
  EstimatorWorker(const EstimatorWorker&) = delete;
  EstimatorWorker& operator=(const EstimatorWorker&) = delete;

  /// Hands records over (a batch with every stream closed ends the input).
  void Feed(RecordBatch&& batch);
  /// Hands the last records over (every stream of `last` closed: the input ends) with what to do with the
  /// final DR side: `after_dead_reckoning` runs once it is complete, while the SLAM finishes (on the DR
  /// thread when threaded), before `Finish` returns. It may read the DR fields only.
  void EndInput(RecordBatch&& last, DeadReckoningTask after_dead_reckoning);
  /// Waits for the DR side (`OnlineEstimator::FinishDeadReckoning`); the reference stays valid and its DR
  /// fields unchanged until `Finish`. @pre the input ended. @throws what the estimator threw.
  const EstimatorOutputs& WaitDeadReckoning();
  /// Waits for the SLAM and the DR task and returns every output. @throws what the estimator (or the task)
  /// threw.
  EstimatorOutputs Finish();

 private:
  void DeadReckoningLoop();
  void SlamLoop();
  void Fail(std::exception_ptr error);  // with mutex_ held

  std::unique_ptr<OnlineEstimator> est_;
  bool threaded_;
  std::mutex mutex_;
  std::condition_variable wake_, slam_wake_, done_;
  std::vector<RecordBatch> inbox_;
  DeadReckoningTask after_dr_;
  bool input_ended_ = false, stop_ = false, dr_done_ = false, slam_done_ = false, dr_task_done_ = false;
  std::uint64_t slam_signal_ = 0;  // counts the DR thread's "submaps formed" and "done" signals
  std::exception_ptr error_;
  const EstimatorOutputs* dr_outputs_ = nullptr;
  std::thread dr_thread_, slam_thread_;
};

}  // namespace seatwin::scenarios
