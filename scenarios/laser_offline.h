#pragma once
/// @file
/// The laser scanner's records triangulated from a dataset's files alone (what `seatwin slam` does with a
/// run's laser scanner): the scanner's belief — its description `calib/laser_scanner.yaml` (the scenario's
/// `sensors.laser_scanner.description`, else the true scanner: scenarios/laser_records.h) and the
/// assumed detection noise `noise.laser_scanner` of `calib/nominal.json` — and its raw measurement
/// `sensors/laser_scanner/stripes.bin`, through the measurement model of optics/stripe_cloud.h. Nothing from
/// truth/ and nothing from sensors/ (the image model): the same code would triangulate a real scanner's
/// recorded pixels. The clouds are the bytes `seatwin run` wrote into `sensors/laser_scanner/scans/`
/// (docs/dataset.md, "laser scan clouds").

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/stripe_cloud.h"
#include "sim/records.h"
#include "sim/run_directory.h"

namespace seatwin::scenarios {

inline constexpr const char* kLaserDescriptionFile = "calib/laser_scanner.yaml";
inline constexpr const char* kLaserStripesFile = "sensors/laser_scanner/stripes.bin";
/// Folders of the per-scan clouds: the run's (`seatwin run`) and the estimate's (`seatwin slam`).
inline constexpr const char* kLaserScansDir = "sensors/laser_scanner/scans/";
inline constexpr const char* kLaserScansEstDir = "est/laser_scanner/scans/";

/// The scanner description as calib/laser_scanner.yaml holds it: every key of `optics::LaserScannerConfig`,
/// numbers as the shortest text that reads back to the same double.
std::string LaserDescriptionToYaml(const optics::LaserScannerConfig& config);
/// Reads it back, strictly (unknown keys, wrong types, out-of-range values are located errors; a failed
/// cross-check of `LaserScannerConfig::Validate` is located at the key it names, `description.<key>`, or at
/// its nearest parent present in the file, else at the root). Keys left out keep `LaserScannerConfig`'s defaults.
/// @throws sim::InputError naming file:line:col and the key.
optics::LaserScannerConfig LaserDescriptionFromYaml(const std::string& text, const std::string& file_for_errors);

/// The assumed 1σ of a detection's (column, row) from calib/nominal.json's `noise.<name>`.
/// @throws sim::InputError naming `file_for_errors` when a figure is missing or negative.
Eigen::Vector2d LaserPixelSigma(const sim::NominalCalibration& calib, const std::string& name,
                                const std::string& file_for_errors);

/// The per-scan clouds of a dataset's laser scanner written into `run` under `kLaserScansEstDir` (and listed
/// in `streams`), triangulated on `threads` threads (the bytes do not depend on it). Nothing when the dataset
/// has no laser stripes. Returns the number of clouds.
/// @throws sim::InputError when a file is missing or malformed.
std::size_t TriangulateLaserDataset(const std::filesystem::path& dataset_dir, const sim::RunDirectory& run,
                                    std::vector<std::string>* streams, int threads);

}  // namespace seatwin::scenarios
