#pragma once
/// @file
/// The sensing stage of a run: every configured sensor sampled on its own schedule from the true vehicle
/// state, records and their truth kept apart, written to `sensors/`, `truth/` and `calib/` as
/// docs/dataset.md documents.
///
/// Sampling: at each dynamics step with true state x(t_k), a sensor whose next scheduled tick is ≤ t_k takes
/// that sample from x(t_k) (schedules are drift-free; with rates dividing the dynamics rate tick and step
/// times coincide). Sample n of sensor s draws from Rng(seed, StreamId(s), n) only, so the records do not
/// depend on thread count. Multibeam pings are started in order here (`MbesModel::BeginPing`) and traced
/// on a `sensors::mbes::PingPipeline` of `threads` threads while the dynamics go on; `FinishSampling` waits
/// for the last ones. Records come back in ping order, identical for any thread count.
///
/// Online estimators: `TakeNewRecords` hands the records produced since its last call over with each
/// stream's watermark, the smallest time stamp any later record of the stream can have: a navigation
/// record is stamped t = t_k + latency (plus the travel time for a USBL fix) at a step t_k ≥ its tick, so
/// the bound is TickTime(next tick) + latency; a ping's stamp is its request's time + latency, so the
/// bound is that of the oldest ping still being traced (or, with none, of the next tick).

#include <array>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "render/ray_scene.h"
#include "scenarios/online_estimator.h"
#include "scenarios/sensors_config.h"
#include "sensors/mbes/mbes.h"
#include "sensors/mbes/ping_pipeline.h"
#include "sensors/nav/ahrs.h"
#include "sensors/nav/depth.h"
#include "sensors/nav/dvl.h"
#include "sensors/nav/usbl.h"
#include "sim/dataset.h"
#include "sim/diagnostics.h"

namespace seatwin::scenarios {

class SensorSuite {
 public:
  /// @throws sim::InputError from the sensor models' validation.
  SensorSuite(const SensorsConfig& config, std::uint64_t seed);

  /// The launch position the vehicle knows (recorded as the belief's initial position).
  void SetInitialPosition(const Eigen::Vector3d& p_W_m) { initial_position_W_m_ = p_W_m; }

  /// Takes every sample due at or before truth.t_ns. `scene` may be null (open water: no DVL/MBES returns);
  /// a non-null scene must outlive `FinishSampling` and be the same on every call, as must `threads`.
  /// Multibeam records may still be in flight until `FinishSampling`.
  /// @pre threads ≥ 1
  void SampleDue(const sim::TrajectorySample& truth, const render::RayScene* scene, int threads,
                 sim::Diagnostics* diagnostics);

  /// Waits for the pings still being traced and stops the pipeline's threads. Call after the last
  /// `SampleDue`, before `Write`, `AsDataset` or `pings()`.
  void FinishSampling(sim::Diagnostics* diagnostics);

  /// Copies the records produced since the last call into `batch` (replacing its content; in index order per
  /// stream) with every stream's watermark (scenarios/record_merge.h): later records of stream k have
  /// t ≥ batch->t_min_ns[k]; kNeverNs for a stream that has no more (absent, or after `FinishSampling`).
  void TakeNewRecords(RecordBatch* batch);
  /// Records produced and not yet taken (pings: those collected in order so far).
  std::size_t new_records() const;
  std::size_t new_pings() const { return pings_.size() - taken_[4]; }

  /// Writes sensors/, truth/ and calib/nominal.json into the run; appends the files to `streams`.
  void Write(const sim::RunDirectory& run, std::vector<std::string>* streams) const;

  /// What the vehicle believes (calib/nominal.json).
  sim::NominalCalibration NominalCalibration() const;

  /// The measurements in memory, as an estimator would read them from the files.
  sim::Dataset AsDataset() const;

  const std::vector<sim::MbesPing>& pings() const { return pings_; }
  const std::vector<sim::MbesPingTruth>& ping_truths() const { return ping_truths_; }
  std::size_t rays_traced() const { return rays_traced_; }

 private:
  // moves the traced pings (all, with `wait`) into the records
  void CollectPings(bool wait, sim::Diagnostics* diagnostics);

  SensorsConfig config_;
  std::uint64_t seed_;
  std::optional<sensors::nav::DvlModel> dvl_;
  std::optional<sensors::nav::AhrsModel> ahrs_;
  std::optional<sensors::nav::DepthModel> depth_;
  std::optional<sensors::nav::UsblModel> usbl_;
  std::unique_ptr<sensors::mbes::MbesModel> mbes_;
  std::unique_ptr<sensors::mbes::PingPipeline> pipeline_;  // after mbes_: destroyed first
  // evolving state
  sensors::nav::DvlState dvl_state_;
  sensors::nav::AhrsState ahrs_state_;
  sensors::nav::DepthState depth_state_;
  sensors::nav::UsblState usbl_state_;
  sensors::mbes::MbesState mbes_state_;
  std::int64_t next_dvl_ = 0, next_ahrs_ = 0, next_depth_ = 0, next_usbl_ = 0, next_mbes_ = 0;
  // records and truth
  std::vector<sim::DvlSample> dvl_samples_;
  std::vector<sensors::nav::DvlTruth> dvl_truth_;
  std::vector<sim::AhrsSample> ahrs_samples_;
  std::vector<sensors::nav::AhrsTruth> ahrs_truth_;
  std::vector<sim::DepthSample> depth_samples_;
  std::vector<sensors::nav::DepthTruth> depth_truth_;
  std::vector<sim::UsblFix> usbl_fixes_;
  std::vector<sensors::nav::UsblTruth> usbl_truth_;
  std::vector<sim::MbesPing> pings_;
  std::vector<sim::MbesPingTruth> ping_truths_;
  std::size_t rays_traced_ = 0;
  // online hand-over: records taken per stream (RecordKind order), pings in flight, sampling state
  std::array<std::size_t, kRecordKinds> taken_{};
  std::deque<sim::TimeNs> in_flight_t_ns_;  // request times of the pings submitted and not yet collected
  bool has_scene_ = false;
  bool finished_ = false;
  Eigen::Vector3d initial_position_W_m_ = Eigen::Vector3d::Zero();
};

}  // namespace seatwin::scenarios
