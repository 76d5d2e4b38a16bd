#pragma once
/// @file
/// The sensing stage of a run: every configured sensor (a slot each, in the order of the `sensors:` keys)
/// sampled on its own schedule from the true vehicle state through the one sensor shape of
/// sensors/sensor.h, records and their truth kept apart, written to `sensors/`, `truth/` and `calib/` as
/// docs/dataset.md documents. Outside `MakeSensorModels` (config → models) nothing here names a concrete
/// sensor.
///
/// Sampling: at each dynamics step with true state x(t_k), a sensor whose next scheduled tick is ≤ t_k takes
/// that sample from x(t_k) (schedules are drift-free; with rates dividing the dynamics rate tick and step
/// times coincide). Sample n of a sensor draws from Rng(seed, its streams, n) only, so the records do not
/// depend on thread count. A pipelined sensor (the multibeam) starts its samples in order here and traces
/// them on its own threads while the dynamics go on; `FinishSampling` waits for the last ones. Records come
/// back in index order, identical for any thread count.
///
/// Online estimators: `TakeNewRecords` hands the records produced since its last call over with each
/// stream's watermark, the smallest time stamp any later record of the stream can have
/// (`sensors::Sensor::StampBound`: a record is stamped t = t_k + latency, plus the travel time for a USBL
/// fix, at a step t_k ≥ its tick, so the bound is that of the oldest sample still in flight or, with none,
/// TickTime(next tick) + latency).

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "render/ray_scene.h"
#include "scenarios/online_estimator.h"
#include "scenarios/sensors_config.h"
#include "sensors/sensor.h"
#include "sim/dataset.h"
#include "sim/diagnostics.h"

namespace seatwin::scenarios {

/// The config → model factory: one model per present key of `config`, in key order (named after the key).
/// @throws sim::InputError from the models' validation, naming sensors.<name>.<key>.
std::vector<std::unique_ptr<sensors::SensorModel>> MakeSensorModels(const SensorsConfig& config);

class SensorSuite {
 public:
  /// The configured sensors against `scene` (null: open water; it must outlive the suite), the pipelined
  /// ones on `threads` threads. @pre threads ≥ 1. @throws sim::InputError from the models' validation.
  SensorSuite(const SensorsConfig& config, std::uint64_t seed, const render::RayScene* scene, int threads);
  /// The models only, not started (their validation and `NominalCalibration`: scenarios/preflight.h); it
  /// takes no samples. The laser scanner's belief is checked against its truth here (LaserBelief).
  SensorSuite(const SensorsConfig& config, std::uint64_t seed);

  /// The launch position the vehicle knows (recorded as the belief's initial position).
  void SetInitialPosition(const Eigen::Vector3d& p_W_m) { initial_position_W_m_ = p_W_m; }

  /// Takes every sample due at or before truth.t_ns. Pipelined records may still be in flight until
  /// `FinishSampling`. @pre started (the constructor with a scene); truth.t_ns does not decrease.
  void SampleDue(const sim::TrajectorySample& truth, sim::Diagnostics* diagnostics);
  /// Waits for the samples still in flight and stops the pipelines' threads. Call after the last
  /// `SampleDue`, before `Write`.
  void FinishSampling(sim::Diagnostics* diagnostics);

  /// Moves copies of the records produced since the last call into `batch` (replacing its content; in index
  /// order per stream) with every stream's watermark (scenarios/record_merge.h): later records of stream k
  /// have t ≥ batch->t_min_ns[k]; kNeverNs for a stream that has no more (absent, or after `FinishSampling`).
  void TakeNewRecords(RecordBatch* batch);
  /// Records produced and not yet taken (of one kind, or of all).
  std::size_t new_records() const;
  std::size_t new_records(sim::RecordKind kind) const;
  /// Records produced so far of one kind.
  std::size_t records(sim::RecordKind kind) const;

  /// Writes calib/nominal.json, then each sensor's sensors/ and truth/ files (for the laser scanner also its
  /// belief's description and the per-scan clouds triangulated with that belief, and its images when
  /// `sensors.laser_scanner.images` asks for them, rendered by the true scanner against the started scene:
  /// scenarios/laser_records.h), into the run; appends the files to `streams`.
  void Write(const sim::RunDirectory& run, std::vector<std::string>* streams) const;

  /// What the vehicle believes (calib/nominal.json).
  sim::NominalCalibration NominalCalibration() const;

 private:
  // one configured sensor: its model (at a fixed address), its run state, its records and truth
  struct Slot {
    std::unique_ptr<sensors::SensorModel> model;
    std::optional<sensors::Sensor> sensor;  // once started
    sensors::SensorLog log;
    std::size_t taken = 0;  // records handed to the estimators
  };
  void Start(const render::RayScene* scene, int threads);
  void Collect(Slot* slot, bool wait, sim::Diagnostics* diagnostics);

  std::uint64_t seed_;
  std::vector<Slot> slots_;
  bool started_ = false, finished_ = false;
  int threads_ = 1;                                // of the pipelines (and of the laser clouds' triangulation)
  const render::RayScene* scene_ = nullptr;        // once started (the laser images are rendered against it)
  std::optional<LaserImagesConfig> laser_images_;  // sensors.laser_scanner.images
  // the laser scanner's belief (its description, or its truth: scenarios/laser_records.h LaserBelief), apart
  // from the truth its model renders with; it triangulates the clouds
  std::optional<optics::LaserScannerConfig> laser_belief_;
  Eigen::Vector3d initial_position_W_m_ = Eigen::Vector3d::Zero();
};

}  // namespace seatwin::scenarios
