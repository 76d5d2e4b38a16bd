#include "scenarios/sensing.h"

#include <utility>

#include "scenarios/laser_records.h"
#include "sensors/sensor_io.h"
#include "sim/assert.h"

namespace seatwin::scenarios {

std::vector<std::unique_ptr<sensors::SensorModel>> MakeSensorModels(const SensorsConfig& config) {
  namespace nav = sensors::nav;
  config.Validate();
  std::vector<std::unique_ptr<sensors::SensorModel>> models;
  const auto add = [&](auto model) {
    models.push_back(std::make_unique<sensors::SensorModel>(std::in_place_type<decltype(model)>, std::move(model)));
  };
  if (config.dvl) add(nav::DvlModel(*config.dvl, "dvl"));
  if (config.ahrs) add(nav::AhrsModel(*config.ahrs, "ahrs"));
  if (config.depth) add(nav::DepthModel(*config.depth, "depth"));
  if (config.usbl) add(nav::UsblModel(*config.usbl, "usbl"));
  if (config.mbes) {
    sensors::mbes::MbesMount mount;
    mount.X_BS_nominal = config.mbes->X_BS.ToPoseVec();
    mount.X_BS_true = sim::Compound(mount.X_BS_nominal, config.mbes->X_BS_error.ToPoseVec());
    add(sensors::mbes::MbesModel(config.mbes->model, mount, "mbes", "sensors.mbes"));
  }
  if (config.gps) add(nav::GpsModel(*config.gps, "gps"));
  if (const auto& l = config.laser_scanner) {
    sensors::laser::LaserStripeMount mount;
    mount.X_BC_nominal = l->X_BS.ToPoseVec();
    mount.X_BC_true = sim::Compound(mount.X_BC_nominal, l->X_BS_error.ToPoseVec());
    add(sensors::laser::LaserStripeModel(l->model, mount, l->latency_s, "laser_scanner", "sensors.laser_scanner",
                                         Eigen::Vector2d(l->column_sigma_px, l->row_sigma_px)));
  }
  return models;
}

SensorSuite::SensorSuite(const SensorsConfig& config, std::uint64_t seed) : seed_(seed) {
  for (auto& model : MakeSensorModels(config)) {
    const sim::RecordKind kind = sensors::KindOf(*model);
    for (const Slot& s : slots_) SEATWIN_DEMAND(s.log.records.index() != static_cast<std::size_t>(kind));
    slots_.push_back(Slot{std::move(model), std::nullopt, sensors::SensorLog(kind), 0});
  }
  if (config.laser_scanner) {
    laser_images_ = config.laser_scanner->images;
    laser_belief_ = LaserBelief(*config.laser_scanner);
  }
}

SensorSuite::SensorSuite(const SensorsConfig& config, std::uint64_t seed, const render::RayScene* scene, int threads)
    : SensorSuite(config, seed) {
  Start(scene, threads);
}

void SensorSuite::Start(const render::RayScene* scene, int threads) {
  SEATWIN_DEMAND(!started_ && threads >= 1);
  for (Slot& s : slots_) s.sensor.emplace(*s.model, seed_, scene, threads);
  threads_ = threads;
  scene_ = scene;
  started_ = true;
}

void SensorSuite::SampleDue(const sim::TrajectorySample& x, sim::Diagnostics* diagnostics) {
  SEATWIN_DEMAND(started_ && !finished_);
  // every sensor's due samples submitted, the finished ones collected (pipelined ones may still trace)
  for (Slot& s : slots_) {
    s.sensor->SubmitDue(x);
    Collect(&s, /*wait=*/false, diagnostics);
  }
}

void SensorSuite::FinishSampling(sim::Diagnostics* diagnostics) {
  for (Slot& s : slots_)
    if (s.sensor) Collect(&s, /*wait=*/true, diagnostics);
  finished_ = true;
}

void SensorSuite::Collect(Slot* slot, bool wait, sim::Diagnostics* diagnostics) {
  std::vector<sensors::SensorSample> ready;
  slot->sensor->Collect(wait, &ready, diagnostics);
  for (auto& sample : ready) slot->log.Append(std::move(sample));
}

std::size_t SensorSuite::new_records() const {
  std::size_t n = 0;
  for (const Slot& s : slots_) n += s.log.size() - s.taken;
  return n;
}

std::size_t SensorSuite::new_records(sim::RecordKind kind) const {
  for (const Slot& s : slots_)
    if (sensors::KindOf(*s.model) == kind) return s.log.size() - s.taken;
  return 0;
}

std::size_t SensorSuite::records(sim::RecordKind kind) const {
  for (const Slot& s : slots_)
    if (sensors::KindOf(*s.model) == kind) return s.log.size();
  return 0;
}

void SensorSuite::TakeNewRecords(RecordBatch* b) {
  b->records.clear();
  b->t_min_ns.fill(kNeverNs);
  for (Slot& s : slots_) {
    // the new records of the stream, then its watermark
    for (std::size_t i = s.taken; i < s.log.size(); ++i) b->records.push_back(s.log.RecordAt(i));
    s.taken = s.log.size();
    if (!finished_ && s.sensor) b->t_min_ns[static_cast<std::size_t>(s.sensor->kind())] = s.sensor->StampBound();
  }
}

sim::NominalCalibration SensorSuite::NominalCalibration() const {
  sim::NominalCalibration c;
  for (const Slot& s : slots_) sensors::AddBelief(*s.model, &c);
  c.initial_position_W_m = initial_position_W_m_;
  return c;
}

void SensorSuite::Write(const sim::RunDirectory& run, std::vector<std::string>* streams) const {
  run.WriteText("calib/nominal.json", sim::NominalCalibrationToJson(NominalCalibration()));
  streams->push_back("calib/nominal.json");
  for (const Slot& s : slots_) {
    sensors::WriteStreams(*s.model, s.log, run, streams);
    // the laser scanner's belief, the per-scan clouds triangulated with it and their truth (laser_records.h)
    if (const auto* laser = std::get_if<sensors::laser::LaserStripeModel>(s.model.get())) {
      const auto& records = std::get<std::vector<sim::LaserStripes>>(s.log.records);
      const auto& truths = std::get<std::vector<sensors::laser::LaserStripesTruth>>(s.log.truths);
      SEATWIN_DEMAND(laser_belief_.has_value());
      WriteLaserScanFiles(*laser, *laser_belief_, records, truths, run, streams, threads_);
      if (laser_images_ && scene_)
        WriteLaserImages(*laser, *laser_images_, records, truths, *scene_, seed_, run, streams, threads_);
    }
  }
}

}  // namespace seatwin::scenarios
