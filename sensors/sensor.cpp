#include "sensors/sensor.h"

#include <algorithm>
#include <utility>

#include "sensors/mbes/ping_pipeline.h"
#include "sim/assert.h"
#include "sim/dataset.h"

namespace seatwin::sensors {

namespace {

// the state of model M (the same position in its list)
template <class M>
using StateOf = std::variant_alternative_t<kKindIndex<M>, SensorState>;

// ---- the members' own Sample signatures, each brought to the one shape ----

SensorSample SampleOne(const nav::AhrsModel& m, const SensorInput& in, const Draws& d, nav::AhrsState* s) {
  auto r = m.Sample(*in.truth, s, d.seed, d.index);
  return {std::move(r.sample), std::move(r.truth)};
}
SensorSample SampleOne(const nav::DepthModel& m, const SensorInput& in, const Draws& d, nav::DepthState* s) {
  auto r = m.Sample(*in.truth, *s, d.seed, d.index);
  return {std::move(r.sample), std::move(r.truth)};
}
SensorSample SampleOne(const nav::DvlModel& m, const SensorInput& in, const Draws& d, nav::DvlState* s) {
  auto r = m.Sample(*in.truth, *in.scene, *s, d.seed, d.index);
  return {std::move(r.sample), std::move(r.truth)};
}
SensorSample SampleOne(const nav::UsblModel& m, const SensorInput& in, const Draws& d, nav::UsblState* s) {
  auto r = m.Sample(*in.truth, in.scene, *s, d.seed, d.index);
  return {std::move(r.fix), std::move(r.truth)};
}
SensorSample SampleOne(const nav::GpsModel& m, const SensorInput& in, const Draws& d, nav::GpsState* /*s*/) {
  auto r = m.Sample(*in.truth, d.seed, d.index);
  return {std::move(r.fix), std::move(r.truth)};
}
SensorSample SampleOne(const mbes::MbesModel& m, const SensorInput& in, const Draws& d, mbes::MbesState* s) {
  auto r = m.Sample(*in.scene, *in.truth, s, d.seed, d.index, /*threads=*/1);
  return {std::move(r.ping), std::move(r.truth)};
}
SensorSample SampleOne(const laser::LaserStripeModel& m, const SensorInput& in, const Draws& d,
                       laser::LaserStripeState* s) {
  auto r = m.Sample(*in.truth, *in.scene, *s, d.seed, d.index);
  return {std::move(r.stripes), std::move(r.truth)};
}

// ---- what the seam asks of every member besides sampling ----

mbes::MbesState InitialStateOne(const mbes::MbesModel&, std::uint64_t /*seed*/) { return {}; }
template <class M>
StateOf<M> InitialStateOne(const M& m, std::uint64_t seed) {
  return m.InitialState(seed);
}

sim::Schedule ScheduleOne(const mbes::MbesModel& m) { return m.PingSchedule(); }
template <class M>
sim::Schedule ScheduleOne(const M& m) {
  return m.schedule();
}

double LatencyOne(const mbes::MbesModel& m) { return m.config().latency_s; }
double LatencyOne(const laser::LaserStripeModel& m) { return m.latency_s(); }
template <class M>
double LatencyOne(const M& m) {
  return m.config().latency_s;
}

bool NeedsSceneOne(const nav::DvlModel&) { return true; }
bool NeedsSceneOne(const mbes::MbesModel&) { return true; }
bool NeedsSceneOne(const laser::LaserStripeModel&) { return true; }
template <class M>
bool NeedsSceneOne(const M&) {
  return false;
}

// the warnings a sample raises (counted in the run's diagnostics)
void Warn(const SensorSample& s, sim::Diagnostics* diagnostics) {
  if (!diagnostics) return;
  const sim::TimeNs t = std::visit([](const auto& truth) { return truth.t_ns; }, s.truth);
  if (const auto* dvl = std::get_if<sim::DvlSample>(&s.record); dvl && !dvl->valid)
    diagnostics->Warn("dvl.no_bottom_lock", "t=" + sim::FormatSeconds(t));
  if (const auto* ping = std::get_if<sim::MbesPing>(&s.record);
      ping && std::none_of(ping->valid.begin(), ping->valid.end(), [](std::uint8_t v) { return v != 0; }))
    diagnostics->Warn("mbes.empty_ping", "t=" + sim::FormatSeconds(t));
}

}  // namespace

SensorState InitialState(const SensorModel& model, std::uint64_t seed) {
  return std::visit([&](const auto& m) -> SensorState { return InitialStateOne(m, seed); }, model);
}

SensorSample Sample(const SensorModel& model, const SensorInput& input, const Draws& draws, SensorState* state) {
  SEATWIN_DEMAND(input.truth != nullptr && state != nullptr && state->index() == model.index());
  SEATWIN_DEMAND(input.scene != nullptr || !NeedsScene(model));
  return std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        return SampleOne(m, input, draws, &std::get<StateOf<M>>(*state));
      },
      model);
}

const std::string& NameOf(const SensorModel& model) {
  return std::visit([](const auto& m) -> const std::string& { return m.name(); }, model);
}

sim::Schedule ScheduleOf(const SensorModel& model) {
  return std::visit([](const auto& m) { return ScheduleOne(m); }, model);
}

sim::TimeNs LatencyOf(const SensorModel& model) {
  return sim::SecondsToNs(std::visit([](const auto& m) { return LatencyOne(m); }, model));
}

bool NeedsScene(const SensorModel& model) {
  return std::visit([](const auto& m) { return NeedsSceneOne(m); }, model);
}

// ---------------------------------------------------------------------------------------------------------

Sensor::Sensor(const SensorModel& model, std::uint64_t seed, const render::RayScene* scene, int threads)
    : model_(&model),
      seed_(seed),
      scene_(scene),
      active_(scene != nullptr || !NeedsScene(model)),
      schedule_(ScheduleOf(model)),
      latency_ns_(LatencyOf(model)),
      state_(InitialState(model, seed)) {
  SEATWIN_DEMAND(threads >= 1);
  // the multibeam's pings are traced on their own threads
  if (const auto* mbes = std::get_if<mbes::MbesModel>(&model); mbes && active_)
    pipeline_ = std::make_unique<mbes::PingPipeline>(*mbes, *scene, threads);
}

Sensor::~Sensor() = default;
Sensor::Sensor(Sensor&&) noexcept = default;
Sensor& Sensor::operator=(Sensor&&) noexcept = default;

void Sensor::SubmitDue(const sim::TrajectorySample& x) {
  if (!active_) return;
  SEATWIN_DEMAND(!finished_);
  for (; schedule_.TickTime(next_) <= x.t_ns; ++next_) {
    const Draws draws{seed_, static_cast<std::uint64_t>(next_)};
    in_flight_t_ns_.push_back(x.t_ns);
    if (pipeline_) {
      // the ping's sequential part here, its tracing on the pipeline's threads
      const auto& m = std::get<mbes::MbesModel>(*model_);
      pipeline_->Submit(m.BeginPing(x, &std::get<mbes::MbesState>(state_), draws.seed, draws.index));
    } else {
      ready_.push_back(Sample(*model_, SensorInput{&x, scene_}, draws, &state_));
    }
  }
}

void Sensor::Collect(bool wait, std::vector<SensorSample>* out, sim::Diagnostics* diagnostics) {
  const std::size_t first = out->size();
  for (; !ready_.empty(); ready_.pop_front()) out->push_back(std::move(ready_.front()));
  if (pipeline_) {
    std::vector<mbes::TracedPing> traced;
    if (wait)
      pipeline_->Finish(&traced);
    else
      pipeline_->TakeReady(&traced);
    for (auto& p : traced) out->push_back({std::move(p.output.ping), std::move(p.output.truth)});
    if (wait) pipeline_.reset();
  }
  // in index order: the in-flight stamps retired, the warnings raised
  for (std::size_t i = first; i < out->size(); ++i) {
    in_flight_t_ns_.pop_front();
    Warn((*out)[i], diagnostics);
  }
  if (wait) finished_ = true;
}

sim::TimeNs Sensor::StampBound() const {
  if (!active_ || finished_) return sim::kNeverNs;
  const sim::TimeNs t = in_flight_t_ns_.empty() ? schedule_.TickTime(next_) : in_flight_t_ns_.front();
  return t + latency_ns_;
}

// ---------------------------------------------------------------------------------------------------------

namespace {
template <class V, std::size_t... I>
V EmptyLists(std::size_t kind, std::index_sequence<I...>) {
  V v;
  ((I == kind ? (v.template emplace<I>(), true) : false) || ...);
  return v;
}
}  // namespace

SensorLog::SensorLog(sim::RecordKind kind)
    : records(
          EmptyLists<sim::RecordList>(static_cast<std::size_t>(kind), std::make_index_sequence<sim::kRecordKinds>{})),
      truths(EmptyLists<TruthList>(static_cast<std::size_t>(kind), std::make_index_sequence<sim::kRecordKinds>{})) {}

void SensorLog::Append(SensorSample&& s) {
  SEATWIN_DEMAND(s.record.index() == records.index() && s.truth.index() == truths.index());
  std::visit(
      [&](auto& list) {
        list.push_back(std::get<typename std::decay_t<decltype(list)>::value_type>(std::move(s.record)));
      },
      records);
  std::visit(
      [&](auto& list) {
        list.push_back(std::get<typename std::decay_t<decltype(list)>::value_type>(std::move(s.truth)));
      },
      truths);
}

std::size_t SensorLog::size() const {
  return std::visit([](const auto& list) { return list.size(); }, records);
}

sim::Record SensorLog::RecordAt(std::size_t i) const {
  return std::visit([&](const auto& list) { return sim::Record(list[i]); }, records);
}

}  // namespace seatwin::sensors
