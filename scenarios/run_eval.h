#pragma once
/// @file
/// Writing and scoring a run's estimates: est/*.tum and est/*_map.ply, and the metrics of docs/metrics.md.
/// Used at the end of `seatwin run` (in memory) and by `seatwin eval RUN_DIR` (from the files).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "render/ray_scene.h"
#include "scenarios/estimators.h"
#include "sim/dataset.h"

namespace seatwin::scenarios {

/// Reads est/*.tum and est/*_map.ply of a run (what evaluation scores: the files, to their precision).
EstimatorOutputs LoadEstimates(const std::filesystem::path& run_dir);

/// Writes est/dr.tum, est/slam.tum, est/usbl.tum (when present) and the maps into the run.
void WriteEstimates(const sim::RunDirectory& run, const EstimatorOutputs& est, std::vector<std::string>* streams);

/// Scores the estimates against truth and writes est/{dr,slam}_map.ply (with each point's distance to the
/// true surface when `scene` is given). `bathymetric` = 2.5D (CBEE computed). Metrics go into `metrics`.
void EvaluateEstimates(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                       const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                       std::vector<std::string>* streams, std::map<std::string, double>* metrics);

/// The metrics map as the JSON of metrics.json (sorted keys, shortest round-trip numbers).
std::string MetricsToJson(const std::map<std::string, double>& metrics);

}  // namespace seatwin::scenarios

namespace seatwin::scenarios {

/// `seatwin slam DATASET --out DIR`: runs the estimators on a run directory's measurements and beliefs
/// only (truth/ is never opened) and writes est/ into `out_dir` (atomically, with a manifest).
/// @throws sim::InputError when the dataset is incomplete or malformed.
EstimatorOutputs RunSlamOnDataset(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_dir,
                                  const std::string& seatwin_version);

/// `seatwin eval RUN_DIR`: re-scores a finished run from its files (truth/, est/, scenario.resolved.yaml
/// for the true surface) and rewrites metrics.json. Returns the metrics.
std::map<std::string, double> EvaluateRunDirectory(const std::filesystem::path& run_dir);

}  // namespace seatwin::scenarios
