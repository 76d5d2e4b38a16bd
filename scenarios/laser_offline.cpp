#include "scenarios/laser_offline.h"

#include <algorithm>

#include "scenarios/internal/yaml_archive.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/sensor_streams.h"

namespace seatwin::scenarios {

namespace fs = std::filesystem;

std::string LaserDescriptionToYaml(const optics::LaserScannerConfig& config) {
  internal::YamlWriteArchive archive;
  optics::LaserScannerConfig copy = config;  // the archive's protocol takes a mutable config
  archive.WriteRoot(copy);
  return "# seatwin: the laser scanner's description as the vehicle believes it (the nominal or a calibration's "
         "estimate; docs/dataset.md, optics/laser_scanner_config.h)\n" +
         archive.str();
}

optics::LaserScannerConfig LaserDescriptionFromYaml(const std::string& text, const std::string& file) {
  const YAML::Node root = internal::ParseYaml(text, file);
  internal::YamlReadArchive archive(file, fs::path(file).parent_path());
  if (!root.IsMap())
    throw sim::InputError(archive.Where(root), "", "a mapping of the scanner's keys", internal::DescribeNode(root));
  optics::LaserScannerConfig config;
  archive.ReadRoot(root, &config);
  try {
    config.Validate("description");
  } catch (const sim::InputError& e) {
    // located at the key it names (description.K: K, else its nearest parent given in the file; else the root)
    std::string path = e.key_path().substr(std::min(e.key_path().size(), std::string("description.").size()));
    while (!path.empty() && !archive.locations().count(path)) {
      const std::size_t dot = path.rfind('.');
      path.resize(dot == std::string::npos ? 0 : dot);
    }
    throw e.Relocated(path.empty() ? archive.Where(root) : archive.locations().at(path));
  }
  return config;
}

Eigen::Vector2d LaserPixelSigma(const sim::NominalCalibration& calib, const std::string& name,
                                const std::string& file) {
  Eigen::Vector2d sigma;
  const char* keys[2] = {"column_sigma_px", "row_sigma_px"};
  const auto sensor = calib.noise.find(name);
  for (int k = 0; k < 2; ++k) {
    const std::string key = "noise." + name + "." + keys[k];
    if (sensor == calib.noise.end() || !sensor->second.count(keys[k]))
      throw sim::InputError(sim::FileLocation{file}, key, "the detection noise of the laser scanner", "nothing");
    sigma[k] = sensor->second.at(keys[k]);
    if (!(sigma[k] >= 0.0)) throw sim::InputError(sim::FileLocation{file}, key, "a σ ≥ 0", sim::FormatDouble(sigma[k]));
  }
  return sigma;
}

std::size_t TriangulateLaserDataset(const fs::path& dataset_dir, const sim::RunDirectory& run,
                                    std::vector<std::string>* streams, int threads) {
  if (!fs::exists(dataset_dir / kLaserStripesFile)) return 0;
  // the belief: the description and the detection noise
  const fs::path description = dataset_dir / kLaserDescriptionFile, nominal = dataset_dir / "calib/nominal.json";
  const optics::LaserScannerConfig config = LaserDescriptionFromYaml(sim::ReadFile(description), description.string());
  const sim::NominalCalibration calib = sim::NominalCalibrationFromJson(sim::ReadFile(nominal), nominal.string());
  const optics::StripeTriangulator model(config, LaserPixelSigma(calib, "laser_scanner", nominal.string()));
  // the measurement, triangulated
  const fs::path stripes = dataset_dir / kLaserStripesFile;
  const std::vector<sim::LaserStripes> records = sim::LaserStripesFromBinary(sim::ReadFile(stripes), stripes.string());
  const std::vector<optics::ScanCloud> clouds = optics::TriangulateScans(model, records, threads);
  for (const optics::ScanCloud& c : clouds) {
    const std::string rel = std::string(kLaserScansEstDir) + optics::ScanCloudFileName(c.scan_index);
    run.WriteText(rel, optics::ScanCloudPly(c));
    streams->push_back(rel);
  }
  return clouds.size();
}

}  // namespace seatwin::scenarios
