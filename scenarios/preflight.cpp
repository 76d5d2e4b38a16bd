#include "scenarios/preflight.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "scenarios/estimators.h"
#include "scenarios/online_estimator.h"
#include "scenarios/sensing.h"
#include "scenes/world_config.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "vehicle/mission.h"
#include "vehicle/simulator.h"

namespace seatwin::scenarios {

namespace {

constexpr double kGB = 1e9;

// ---- the memory model: calibration ----
// Peak RSS ≈ base + world + sensing, each linear in what it holds. Measured (2026-12-20, main at 6e39064,
// Release) with `/usr/bin/time -v build/tools/seatwin run S.yaml --out DIR --threads 2`, the report's
// Python child sampled apart (it peaks at 0.1–0.35 GB while seatwin holds about half its own peak, so the
// seatwin process's peak is the run's):
//
//   scenario (simulated time)                          world cells  beams    peak RSS  estimate
//   seabed 100 m × 100 m at 0.5 m, no sensors (1 s)       0.04 M      0      0.16 GB   0.31 GB
//   seabed 1 km × 1 km at 0.5 m, no sensors (1 s)         4.0 M       0      0.72 GB   0.88 GB
//   seabed 2 km × 2 km at 0.5 m, no sensors (1 s)        16.0 M       0      2.45 GB   2.61 GB
//   harbour_pantilt_short (347 s)                         0.01 M   0.22 M    0.24 GB   0.45 GB
//   pockmarks_survey_short (910 s)                        0.09 M   0.35 M    0.37 GB   0.50 GB
//   rock_orbits_short (876 s)                             0.06 M   0.56 M    0.40 GB   0.57 GB
//   pockmarks_survey, first 600 s (before the twin)      0.36 M   3.07 M    1.23 GB   1.24 GB
//   pockmarks_survey (4767 s; docs/scenarios.md, 840f126) 0.36 M  24.4 M    7.03 GB   8.20 GB
// and (2026-12-21, main at 69f5f83: the Tasmania twin, 260 kHz multibeam, 0.5 m/s; docs/slam_twins.md),
// with 320 B per beam:
//   pockmarks_survey, first 600 s                                            0.97 GB   see the test
//   pockmarks_survey (7932 s planned)                     0.36 M  25.4 M    8.26 GB   see the test
//   harbour_pantilt (the Sant Feliu twin)                                    1.27 GB
//
// (estimates with the mission-time rule below; the 2 km and 1 km worlds fit 144 B per cell = 1 vertex +
// 2 triangles; the 600 s and full surveys 272 B per beam, above a 0.3 GB intercept, before the twin; the twin's
// 600 s and full runs need 320 B per beam for the estimate to stay above the peak.) World: the Scene
// (12 B per vertex and per triangle), RayScene's own copy plus a 4 B first-vertex index per triangle,
// Embree's BVH (compact above 4 M triangles) and the collision index of vehicle/physics. Sensing, per beam
// of every ping: the ping and its truth (41 B), the DR and SLAM maps, the submaps, the evaluation. Small
// runs are over-estimated (fixed costs of the estimators), large ones by 5–20 %.
constexpr double kBaseBytes = 0.3 * kGB;
constexpr double kBytesPerWorldVertex = 24.0;
constexpr double kBytesPerWorldTriangle = 60.0;
constexpr double kBytesPerBeam = 320.0;
constexpr double kBytesPerNavRecord = 200.0;    // the record, its truth, the estimators' copies
constexpr double kBytesPerTruthSample = 330.0;  // TrajectorySample (104 B) + its TUM and CSV text
constexpr double kBytesPerLaserRow = 48.0;      // a detection (3 floats) and its truth (7 floats, an id)
// Sensing time of a run that stops at the mission's end: the plan's lines at their speeds and its holds,
// times this factor (measured: real/planned = 1.005–1.056 on the five runs above that completed their
// mission), plus the settle holds' time-outs in full (what they wait at most; real: 8–47 s of 300 s).
constexpr double kMissionTimeFactor = 1.06;
// importing a glTF holds the file, tinygltf's decoded buffers and our mesh at once
constexpr double kGltfImportBytesPerFileByte = 4.0;

std::string Gb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes >= 10 * kGB ? "%.0f GB" : "%.1f GB", bytes / kGB);
  return buf;
}

std::string Millions(std::uint64_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f M", static_cast<double>(n) / 1e6);
  return buf;
}

// the time a run that stops at the mission's end flies (see kMissionTimeFactor)
double EstimatedMissionTime(const vehicle::MissionConfig& mission) {
  const vehicle::MissionPlan plan = vehicle::CompileMission(mission);
  double planned_s = 0.0, settle_s = 0.0;
  for (const vehicle::Leg& leg : plan.legs) {
    if (leg.type == vehicle::Leg::Type::kHold) {
      planned_s += leg.duration_s;
      settle_s += leg.settle_timeout_s;
    } else {
      const double speed = leg.speed_mps > 0.0 ? leg.speed_mps : mission.speed_mps;
      planned_s += (leg.b_W - leg.a_W).norm() / speed;
    }
  }
  return kMissionTimeFactor * planned_s + settle_s;
}

// step 2: what Run constructs before the world is used (the vehicle's checks do not need a scene but for
// altitude mode, which needs a world: checked here as Run would)
void CheckVehicleAndSensors(const Scenario& s) {
  vehicle::MissionConfig mission = s.mission;
  if (!s.world.objects.empty()) mission.vertical_mode = "depth";  // (altitude mode has a world to measure)
  const vehicle::Simulator vehicle_sim(s.vehicle, mission, s.current, nullptr, s.random_seed);
  SensorSuite sensors(s.sensors, s.random_seed);
  sensors.SetInitialPosition(s.mission.start.translation_m);
  if (!s.world.objects.empty() && s.sensors.mbes) {
    const EstimatorConfig est = EstimatorConfigFrom(s.slam, s.sensors.mbes->model.pan_tilt.enabled);
    const OnlineEstimator estimator(sensors.NominalCalibration(), est, s.sensors.usbl.has_value());
  }
}

// the knob that sets an object's size: where a memory refusal points
std::string SizeKey(const scenes::WorldObjectConfig& o, std::size_t i) {
  const std::string key = scenes::WorldObjectKey(i);
  const std::string kind = o.Kind(key);
  if (kind == "seabed") return key + ".seabed.resolution_m";
  if (kind == "harbour") return key + ".harbour.seabed_resolution_m";
  if (kind == "gltf") return key + ".gltf";
  return key;
}

double LimitGb(const PreflightOptions& options) {
  const double gb = options.max_memory_gb ? *options.max_memory_gb : DefaultMaxMemoryGb();
  return (gb > 0.0 && std::isfinite(gb)) ? gb : 0.0;
}

[[noreturn]] void RefuseMemory(const std::string& key, const std::string& found, double limit_gb,
                               const PreflightOptions& options) {
  const std::string origin = options.max_memory_gb ? "the limit given" : "80 % of this machine's memory";
  throw sim::InputError(sim::FileLocation{}, key,
                        "a run that fits in " + Gb(limit_gb * kGB) + " (" + origin + "; raise it with " +
                            options.override_hint + ")",
                        found);
}

// the world's size per object (step 3): seabeds and harbours counted, glTF assets imported; the other
// generators are small (bounded by their parameter ranges) and left for step 5
struct WorldSize {
  std::uint64_t vertices = 0, triangles = 0;
  std::uint64_t largest_triangles = 0;
  std::string largest_key = "world";
  std::vector<std::size_t> deferred;  // objects generated in step 5
};

WorldSize MeasureWorld(const Scenario& s, double limit_gb, const PreflightOptions& options) {
  WorldSize w;
  for (std::size_t i = 0; i < s.world.objects.size(); ++i) {
    const scenes::WorldObjectConfig& o = s.world.objects[i];
    const std::string kind = o.Kind(scenes::WorldObjectKey(i));
    std::uint64_t vertices = 0, triangles = 0;
    if (const auto m = scenes::EstimateGeneratedMesh(o)) {
      vertices = m->vertices;
      triangles = m->triangles;
      if (kind == "harbour") w.deferred.push_back(i);
    } else if (kind == "gltf") {
      std::error_code ec;
      const double file_bytes = static_cast<double>(std::filesystem::file_size(*o.gltf, ec));
      if (!ec && limit_gb > 0.0 && kBaseBytes + kGltfImportBytesPerFileByte * file_bytes > limit_gb * kGB)
        RefuseMemory(SizeKey(o, i),
                     "an asset of " + Gb(file_bytes) + " (importing it needs ≈ " +
                         Gb(kGltfImportBytesPerFileByte * file_bytes) + ")",
                     limit_gb, options);
      const scenes::Scene part = scenes::BuildWorldObject(o, i, s.random_seed, "", options.diagnostics);
      for (const scenes::SceneObject& so : part.objects) {
        vertices += so.mesh.vertices.size();
        triangles += so.mesh.triangles.size();
      }
    } else {
      w.deferred.push_back(i);
    }
    w.vertices += vertices;
    w.triangles += triangles;
    if (triangles > w.largest_triangles) {
      w.largest_triangles = triangles;
      w.largest_key = SizeKey(o, i);
    }
  }
  return w;
}

}  // namespace

std::string MemoryEstimate::ToString() const {
  std::ostringstream o;
  o << "≈ " << Gb(total_bytes()) << " (world " << Gb(world_bytes) << ": " << Millions(world_triangles) << " triangles, "
    << Millions(world_vertices) << " vertices; sensing " << Gb(sensing_bytes) << ": " << Millions(mbes_beams)
    << " beams, " << Millions(nav_records) << " navigation records over "
    << sim::FormatDouble(std::round(sensing_duration_s)) << " s; base " << Gb(base_bytes) << ")";
  return o.str();
}

MemoryEstimate EstimateRunMemory(const Scenario& s, std::uint64_t world_vertices, std::uint64_t world_triangles) {
  MemoryEstimate m;
  m.world_vertices = world_vertices;
  m.world_triangles = world_triangles;
  m.sensing_duration_s = s.duration_s;
  if (s.stop_at_mission_end) m.sensing_duration_s = std::min(s.duration_s, EstimatedMissionTime(s.mission));
  const double t = m.sensing_duration_s;
  const auto count = [t](double rate_hz) { return static_cast<std::uint64_t>(std::floor(t * rate_hz)) + 1; };
  const SensorsConfig& sc = s.sensors;
  if (sc.mbes)
    m.mbes_beams = count(sc.mbes->model.ping_rate_hz) * static_cast<std::uint64_t>(sc.mbes->model.beam_count);
  if (sc.dvl) m.nav_records += count(sc.dvl->rate_hz);
  if (sc.ahrs) m.nav_records += count(sc.ahrs->rate_hz);
  if (sc.depth) m.nav_records += count(sc.depth->rate_hz);
  if (sc.usbl) m.nav_records += count(sc.usbl->rate_hz);
  if (sc.gps) m.nav_records += count(sc.gps->rate_hz);
  // the laser scanner: per image a record and at most one detection per row
  double laser_rows = 0.0;
  if (const auto& l = sc.laser_scanner) {
    m.nav_records += count(l->model.scan.camera_rate_hz);
    laser_rows = static_cast<double>(count(l->model.scan.camera_rate_hz)) * l->model.camera.height_px;
  }
  m.truth_samples = count(s.vehicle.rate_hz);  // every step is kept until written (decimation aside)
  m.world_bytes = kBytesPerWorldVertex * static_cast<double>(world_vertices) +
                  kBytesPerWorldTriangle * static_cast<double>(world_triangles);
  m.sensing_bytes = kBytesPerBeam * static_cast<double>(m.mbes_beams) +
                    kBytesPerNavRecord * static_cast<double>(m.nav_records) +
                    kBytesPerTruthSample * static_cast<double>(m.truth_samples) + kBytesPerLaserRow * laser_rows;
  m.base_bytes = kBaseBytes;
  m.largest_key = m.world_bytes >= m.sensing_bytes ? "world" : (sc.mbes ? "sensors.mbes" : "duration_s");
  return m;
}

PreflightReport Preflight(const Scenario& s, const PreflightOptions& options) {
  try {
    s.Validate();               // 1
    CheckVehicleAndSensors(s);  // 2
    PreflightReport report;
    report.max_memory_gb = LimitGb(options);
    WorldSize world = MeasureWorld(s, report.max_memory_gb, options);       // 3
    report.memory = EstimateRunMemory(s, world.vertices, world.triangles);  // 4
    if (report.memory.largest_key == "world") report.memory.largest_key = world.largest_key;
    if (report.max_memory_gb > 0.0 && report.memory.total_bytes() > report.max_memory_gb * kGB)
      RefuseMemory(report.memory.largest_key, "an estimated " + report.memory.ToString(), report.max_memory_gb,
                   options);
    for (std::size_t i : world.deferred) {  // 5
      const scenes::WorldObjectConfig& o = s.world.objects[i];
      const scenes::Scene part = scenes::BuildWorldObject(o, i, s.random_seed, "", options.diagnostics);
      if (o.Kind(scenes::WorldObjectKey(i)) == "harbour") continue;  // (counted in 3)
      for (const scenes::SceneObject& so : part.objects) {
        world.vertices += so.mesh.vertices.size();
        world.triangles += so.mesh.triangles.size();
      }
    }
    // (pipes and tank are small: the estimate with them is reported, not checked again)
    const std::string key = report.memory.largest_key;
    report.memory = EstimateRunMemory(s, world.vertices, world.triangles);
    report.memory.largest_key = key;
    return report;
  } catch (const sim::InputError& e) {
    throw s.source.Locate(e);
  }
}

namespace {
// "MemTotal:       24683728 kB" → bytes; 0 when absent
double MemTotalBytes(const std::filesystem::path& meminfo) {
  std::ifstream in(meminfo);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MemTotal:", 0) != 0) continue;
    std::istringstream fields(line.substr(9));
    double kb = 0.0;
    if (fields >> kb) return kb * 1024.0;
  }
  return 0.0;
}

double CgroupLimitBytes(const std::filesystem::path& memory_max) {
  std::ifstream in(memory_max);
  std::string value;
  if (!(in >> value) || value == "max") return 0.0;
  try {
    return std::stod(value);
  } catch (const std::exception&) {
    return 0.0;
  }
}
}  // namespace

double DefaultMaxMemoryGb(const std::filesystem::path& meminfo, const std::filesystem::path& cgroup_memory_max) {
  double bytes = MemTotalBytes(meminfo);
  const double cgroup = CgroupLimitBytes(cgroup_memory_max);
  if (cgroup > 0.0 && (bytes <= 0.0 || cgroup < bytes)) bytes = cgroup;
  return 0.8 * bytes / kGB;
}

}  // namespace seatwin::scenarios
