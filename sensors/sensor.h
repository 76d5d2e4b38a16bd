#pragma once
/// @file
/// The sensor seam: the closed set of sensor models of a run, listed in one place (`SensorModel`, pbrt's
/// one-line list), and the one shape every member samples through:
///
///     Sample(model, {truth, scene}, {seed, index}, &state) → {record, truth}
///
/// Inputs: the true vehicle state x(t_k) at the dynamics step that takes the sample, the scene
/// (`render::RayScene`, null in open water), the randomness of sample `index` (every draw from
/// sim::Rng(seed, stream, index), the streams named after the model: StreamId(name), StreamId(name +
/// ".beam"), …), and the model's evolving state (the model is const: MuJoCo's model/data split). Output:
/// one measurement record of the closed set sim::Record (what an estimator reads) and its truth, kept
/// apart (`SensorTruth`, written to truth/ only). Alternative i of `SensorModel` emits alternative i of
/// sim::Record (its sim::RecordKind), keeps alternative i of `SensorState` and reports alternative i of
/// `SensorTruth`.
///
/// Pipelined sensors: `Sensor` runs one model through a run as a submit/collect pair. Samples are
/// submitted in index order at their ticks and collected in index order. A synchronous model samples
/// inside the submission; the multibeam does its sequential part there (`MbesModel::BeginPing`: the
/// pan-and-tilt state) and traces the ping on the threads of a `mbes::PingPipeline` while the vehicle flies
/// on. A sample depends only on (model, x, scene, seed, index, the state's sequence), so the records are
/// identical for any thread count.
///
/// Adding a sensor: a model with its record (sim/records.h), state and truth types, one alternative in
/// each list below (same position), its overloads in sensor.cpp and its streams in sensor_io.cpp.

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "render/ray_scene.h"
#include "sensors/laser/laser_stripes.h"
#include "sensors/mbes/mbes.h"
#include "sensors/nav/ahrs.h"
#include "sensors/nav/depth.h"
#include "sensors/nav/dvl.h"
#include "sensors/nav/gps.h"
#include "sensors/nav/usbl.h"
#include "sim/diagnostics.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors {

namespace mbes {
class PingPipeline;
}  // namespace mbes

/// The closed set of sensor models (index-aligned with sim::Record).
using SensorModel = std::variant<nav::AhrsModel, nav::DepthModel, nav::DvlModel, nav::UsblModel, nav::GpsModel,
                                 mbes::MbesModel, laser::LaserStripeModel>;
/// Each model's evolving state (bias random walks, pan-and-tilt sweep), owned by the run, not the model.
using SensorState = std::variant<nav::AhrsState, nav::DepthState, nav::DvlState, nav::UsblState, nav::GpsState,
                                 mbes::MbesState, laser::LaserStripeState>;
/// The truth of one sample (truth/ only; estimators never see it).
using SensorTruth = std::variant<nav::AhrsTruth, nav::DepthTruth, nav::DvlTruth, nav::UsblTruth, nav::GpsTruth,
                                 sim::MbesPingTruth, laser::LaserStripesTruth>;
static_assert(std::variant_size_v<SensorModel> == sim::kRecordKinds &&
              std::variant_size_v<SensorState> == sim::kRecordKinds &&
              std::variant_size_v<SensorTruth> == sim::kRecordKinds);

/// The position of model type M in `SensorModel`: its record kind, the index of its state, truth and lists.
template <class M, class V = SensorModel>
struct KindIndex;
template <class M, class... U>
struct KindIndex<M, std::variant<U...>> {
  static constexpr std::size_t value = [] {
    constexpr bool same[] = {std::is_same_v<M, U>...};
    std::size_t i = 0;
    while (!same[i]) ++i;
    return i;
  }();
};
template <class M>
inline constexpr std::size_t kKindIndex = KindIndex<M>::value;

/// What a sample is taken from. @pre truth != nullptr; scene outlives the call (null: open water).
struct SensorInput {
  const sim::TrajectorySample* truth = nullptr;  ///< x(t_k): true pose X_WB and body velocity of B
  const render::RayScene* scene = nullptr;
};

/// The randomness of one sample: draws from sim::Rng(seed, the model's streams, index) only.
struct Draws {
  std::uint64_t seed = 0;
  std::uint64_t index = 0;  ///< the sample's number in its sensor's schedule
};

/// One sample: the measurement record and its truth, apart.
struct SensorSample {
  sim::Record record;
  SensorTruth truth;
};

/// The state a model starts a run with (its constant biases drawn from the seed).
SensorState InitialState(const SensorModel& model, std::uint64_t seed);

/// The one sampling shape: sample `draws.index` of `model` from `input`, advancing `state` (a multibeam ping
/// is traced on the calling thread).
/// @pre state holds the model's alternative; input.scene != nullptr when NeedsScene(model).
SensorSample Sample(const SensorModel& model, const SensorInput& input, const Draws& draws, SensorState* state);

/// The model's stream name (sensors/<name>/, truth/<name>_truth.*, calib keys).
const std::string& NameOf(const SensorModel& model);
/// Its record kind (the variant index).
inline sim::RecordKind KindOf(const SensorModel& model) { return static_cast<sim::RecordKind>(model.index()); }
/// The tick times of its samples.
sim::Schedule ScheduleOf(const SensorModel& model);
/// Delay from the tick's step time to the record's stamp (the USBL adds the reply's travel time).
sim::TimeNs LatencyOf(const SensorModel& model);
/// True when the model samples only against a scene (no samples in open water).
bool NeedsScene(const SensorModel& model);

/// One sensor through a run: its model, its state and its samples in flight (the submit/collect pair).
/// Not thread-safe: one thread submits and collects (the multibeam's own workers only trace).
class Sensor {
 public:
  /// `model` and `scene` (null: open water) must outlive the sensor and not change. `threads` ≥ 1 trace the
  /// multibeam's pings (T − 1 workers plus the caller; ignored by the other models).
  Sensor(const SensorModel& model, std::uint64_t seed, const render::RayScene* scene, int threads);
  ~Sensor();
  Sensor(Sensor&&) noexcept;
  Sensor& operator=(Sensor&&) noexcept;

  const SensorModel& model() const { return *model_; }
  sim::RecordKind kind() const { return KindOf(*model_); }
  /// False when the model needs a scene and has none: it takes no samples.
  bool active() const { return active_; }

  /// Submits every sample whose tick is ≤ x.t_ns (in index order), each taken from `x`.
  /// @pre x.t_ns does not decrease from call to call; not finished (Collect with `wait`).
  void SubmitDue(const sim::TrajectorySample& x);

  /// Moves the finished samples that follow every earlier one to the back of `out` (index order) and warns
  /// about them (no bottom lock, empty ping). With `wait`: every submitted sample, then the sensor is
  /// finished (its worker threads stopped, nothing more submitted).
  /// @throws what tracing a ping threw.
  void Collect(bool wait, std::vector<SensorSample>* out, sim::Diagnostics* diagnostics);

  /// Every record not yet collected has a stamp ≥ this (sim::kNeverNs: inactive or finished): the stamp
  /// bound of the oldest sample in flight, or of the next tick.
  sim::TimeNs StampBound() const;
  /// Samples submitted so far.
  std::uint64_t submitted() const { return static_cast<std::uint64_t>(next_); }

 private:
  const SensorModel* model_;
  std::uint64_t seed_;
  const render::RayScene* scene_;
  bool active_ = false;
  bool finished_ = false;
  sim::Schedule schedule_;
  sim::TimeNs latency_ns_ = 0;
  SensorState state_;
  std::int64_t next_ = 0;                         // index of the next sample
  std::deque<SensorSample> ready_;                // synchronous samples not yet collected
  std::deque<sim::TimeNs> in_flight_t_ns_;        // step times of the samples submitted and not yet collected
  std::unique_ptr<mbes::PingPipeline> pipeline_;  // the multibeam's tracing threads
};

/// The samples of one sensor over a run, records and truth apart, each list of its own type (alternative
/// i of both for a model of kind i), in index order.
using TruthList = sim::ListsOf<SensorTruth>;
struct SensorLog {
  sim::RecordList records;
  TruthList truths;

  /// Empty lists of `kind`.
  explicit SensorLog(sim::RecordKind kind);
  /// Appends a sample. @pre its alternatives are of this log's kind.
  void Append(SensorSample&& sample);
  std::size_t size() const;
  /// Record i as a sim::Record (a copy).
  sim::Record RecordAt(std::size_t i) const;
};

}  // namespace seatwin::sensors
