#include "scenarios/scenario.h"

#include "scenarios/internal/yaml_archive.h"
#include "scenarios/laser_offline.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/input_limits.h"

namespace seatwin::scenarios {

namespace internal {
const char* EmbeddedDefaultScenario();  // generated from scenarios/default.yaml (embedded_default.cpp.in)
}  // namespace internal

Scenario LoadScenarioString(const std::string& yaml, const std::string& file, const std::filesystem::path& base_dir) {
  const YAML::Node root = internal::ParseYaml(yaml, file);
  internal::YamlReadArchive archive(file, base_dir);
  if (!root.IsMap())
    throw sim::InputError(archive.Where(root), "", "a mapping with schema_version and random_seed",
                          internal::DescribeNode(root));
  // mandatory keys first, so their absence is reported before anything else
  for (const char* key : {"schema_version", "random_seed"}) {
    if (!root[key].IsDefined())
      throw sim::InputError(archive.Where(root), key, "the mandatory key '" + std::string(key) + "'", "nothing");
  }
  Scenario s;
  archive.ReadRoot(root, &s);
  s.source = ScenarioSource(file, archive.locations());
  // cross-field validation, with errors located at the key they name
  try {
    s.Validate();
  } catch (const sim::InputError& e) {
    throw s.source.Locate(e);
  }
  // referenced glTF files must exist (relative to the scenario's folder)
  for (std::size_t i = 0; i < s.world.objects.size(); ++i) {
    auto& gltf = s.world.objects[i].gltf;
    if (!gltf) continue;
    std::filesystem::path p(*gltf);
    if (p.is_relative()) p = base_dir / p;
    const std::string key = "world.objects[" + std::to_string(i) + "].gltf";
    if (!std::filesystem::is_regular_file(p))
      throw sim::InputError(s.source.LocationOf(key), key, "an existing .gltf/.glb file",
                            "'" + *gltf + "' (no such file: " + p.string() + ")");
    *gltf = std::filesystem::absolute(p).lexically_normal().string();
  }
  // the laser scanner's description (its belief), errors located in that file
  if (auto& l = s.sensors.laser_scanner; l && l->description)
    l->belief = LaserDescriptionFromYaml(sim::ReadFile(*l->description), *l->description);
  return s;
}

ScenarioSource::ScenarioSource(std::string file, std::map<std::string, sim::FileLocation> locations)
    : data_(std::make_shared<const Data>(Data{std::move(file), std::move(locations)})) {}

sim::FileLocation ScenarioSource::LocationOf(std::string path) const {
  if (!data_) return sim::FileLocation{};
  while (true) {
    const auto it = data_->locations.find(path);
    if (it != data_->locations.end()) return it->second;
    const std::size_t cut = path.find_last_of(".[");
    if (cut == std::string::npos || path.empty()) return sim::FileLocation{data_->file};
    path.resize(cut);
  }
}

sim::InputError ScenarioSource::Locate(const sim::InputError& e) const {
  // (an error without a key that names its own file, e.g. an asset's, keeps it)
  if (e.where().line > 0 || !data_ || (e.key_path().empty() && !e.where().file.empty())) return e;
  return e.Relocated(LocationOf(e.key_path()));
}

void Scenario::Validate() const {
  world.Validate();
  vehicle.Validate("vehicle");
  mission.Validate("mission");
  current.Validate("current");
  sensors.Validate();
  ValidateSensorRates();
  if (manipulator) manipulator->Validate();
  if (slam.submap_min_size_m > slam.submap_max_size_m)
    throw sim::InputError(sim::FileLocation{}, "slam.submap_min_size_m", "at most slam.submap_max_size_m",
                          sim::FormatDouble(slam.submap_min_size_m));
  if (slam.estimate_roll_bias && slam.backend != "graph")
    throw sim::InputError(sim::FileLocation{}, "slam.estimate_roll_bias", "false with slam.backend: " + slam.backend,
                          "true");
}

void Scenario::ValidateSensorRates() const {
  // a sensor samples the dynamics steps, so it cannot be faster than them: above vehicle.rate_hz two samples
  // would take the same step and share a time stamp, which the dataset readers refuse as a duplicated record
  const auto check = [&](const char* key, double rate_hz) {
    if (rate_hz > vehicle.rate_hz)
      throw sim::InputError(sim::FileLocation{}, key,
                            "at most vehicle.rate_hz (" + sim::FormatDouble(vehicle.rate_hz) +
                                " Hz: a sensor samples the dynamics steps)",
                            sim::FormatDouble(rate_hz));
  };
  if (sensors.dvl) check("sensors.dvl.rate_hz", sensors.dvl->rate_hz);
  if (sensors.ahrs) check("sensors.ahrs.rate_hz", sensors.ahrs->rate_hz);
  if (sensors.depth) check("sensors.depth.rate_hz", sensors.depth->rate_hz);
  if (sensors.usbl) check("sensors.usbl.rate_hz", sensors.usbl->rate_hz);
  if (sensors.mbes) check("sensors.mbes.ping_rate_hz", sensors.mbes->model.ping_rate_hz);
  if (sensors.gps) check("sensors.gps.rate_hz", sensors.gps->rate_hz);
  if (sensors.laser_scanner)
    check("sensors.laser_scanner.scan.camera_rate_hz", sensors.laser_scanner->model.scan.camera_rate_hz);
}

void SensorsConfig::Validate() const {
  if (dvl) dvl->Validate("sensors.dvl");
  if (ahrs) ahrs->Validate("sensors.ahrs");
  if (depth) depth->Validate("sensors.depth");
  if (usbl) usbl->Validate("sensors.usbl");
  if (mbes) mbes->model.Validate("sensors.mbes");
  if (gps) gps->Validate("sensors.gps");
  if (laser_scanner) laser_scanner->model.Validate("sensors.laser_scanner");
  if (laser_scanner && laser_scanner->images && laser_scanner->model.imaging.adc_bits > 16)
    throw sim::InputError(sim::FileLocation{}, "sensors.laser_scanner.images",
                          "sensors.laser_scanner.imaging.adc_bits at most 16 (a 16-bit PNG holds the DN)",
                          "adc_bits: " + std::to_string(laser_scanner->model.imaging.adc_bits));
}

std::filesystem::path ScenarioBaseDir(const std::filesystem::path& scenario_file) {
  return scenario_file.has_parent_path() ? scenario_file.parent_path() : std::filesystem::path(".");
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  const std::string text = sim::ReadFileCapped(path, sim::kMaxScenarioFileBytes, "kMaxScenarioFileBytes");
  return LoadScenarioString(text, path.string(), ScenarioBaseDir(path));
}

std::string SaveScenario(const Scenario& scenario) {
  internal::YamlWriteArchive archive;
  Scenario copy = scenario;
  archive.WriteRoot(copy);
  return archive.str();
}

const char* DefaultScenarioYaml() { return internal::EmbeddedDefaultScenario(); }

Scenario DefaultScenario() { return LoadScenarioString(DefaultScenarioYaml(), "<embedded default scenario>", "."); }

}  // namespace seatwin::scenarios
