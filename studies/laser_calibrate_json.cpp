// The scanner description as JSON through its Serialize (laser_calibrate.h): a write archive over nlohmann's
// ordered JSON (the keys in Serialize's order); read back through the scenarios' YAML reader (JSON is YAML).
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>
#include <vector>

#include "scenarios/laser_offline.h"
#include "scenarios/scenario.h"
#include "sim/error.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

using ordered = nlohmann::ordered_json;

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

class JsonWriteArchive {
 public:
  explicit JsonWriteArchive(ordered* node) : node_(node) {}

  template <class T, class... Constraint>
  void Visit(const char* key, T* value, const Constraint&...) {
    if constexpr (IsOptional<T>::value) {
      if (value->has_value()) Put(&(*node_)[key], &**value);
    } else {
      Put(&(*node_)[key], value);
    }
  }

 private:
  template <class T>
  static void Put(ordered* j, T* v) {
    if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      *j = ordered::array({v->x(), v->y(), v->z()});
    } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string> ||
                         std::is_same_v<T, std::vector<double>>) {
      *j = *v;
    } else {
      *j = ordered::object();
      JsonWriteArchive sub(j);
      v->Serialize(&sub);
    }
  }

  ordered* node_;
};

}  // namespace

std::string DescriptionToJson(const optics::LaserScannerConfig& config) {
  ordered root = ordered::object();
  JsonWriteArchive archive(&root);
  optics::LaserScannerConfig copy = config;  // Serialize takes a mutable config
  copy.Serialize(&archive);
  return root.dump(2) + "\n";
}

optics::LaserScannerConfig DescriptionFromJson(const std::string& text, const std::string& file) {
  return scenarios::LaserDescriptionFromYaml(text, file);
}

void WriteFileAtomically(const std::filesystem::path& file, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  bool written = false;
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (os) {
      os.write(text.data(), static_cast<std::streamsize>(text.size()));
      os.flush();
      os.close();
      written = !os.fail();
    }
  }
  std::error_code ec;
  if (written) fs::rename(tmp, file, ec);
  if (!written || ec) {
    fs::remove(tmp, ec);
    throw sim::InputError(sim::FileLocation{file.string()},
                          "cannot write " + file.string() + (written ? " (rename failed)" : " (write failed)"));
  }
}

optics::LaserScannerConfig DescriptionFromFile(const std::filesystem::path& file) {
  std::ifstream is(file, std::ios::binary);
  if (!is) throw sim::InputError(sim::FileLocation{file.string()}, "cannot read " + file.string());
  std::stringstream text;
  text << is.rdbuf();
  return DescriptionFromJson(text.str(), file.string());
}

namespace {
scenarios::Scenario ScenarioWithLaser(const std::filesystem::path& scenario_file) {
  scenarios::Scenario s = scenarios::LoadScenarioFile(scenario_file);
  if (!s.sensors.laser_scanner)
    throw sim::InputError(sim::FileLocation{scenario_file.string()}, "sensors.laser_scanner",
                          "a scenario with a laser scanner", "none in " + scenario_file.string());
  return s;
}
}  // namespace

optics::LaserScannerConfig ScenarioScanner(const std::filesystem::path& scenario_file) {
  return ScenarioWithLaser(scenario_file).sensors.laser_scanner->model;
}

std::string ScenarioWithScanner(const std::filesystem::path& scenario_file, const optics::LaserScannerConfig& truth,
                                const std::optional<std::filesystem::path>& description) {
  scenarios::Scenario s = ScenarioWithLaser(scenario_file);
  scenarios::LaserScannerSensorConfig& laser = *s.sensors.laser_scanner;
  laser.model = truth;
  laser.belief.reset();
  laser.description.reset();
  if (description) laser.description = std::filesystem::absolute(*description).lexically_normal().string();
  return scenarios::SaveScenario(s);
}

}  // namespace seatwin::studies
