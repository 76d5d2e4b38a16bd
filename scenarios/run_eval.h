#pragma once
/// @file
/// Writing and scoring a run's estimates: est/*.tum and est/*_map.ply, and the metrics of docs/metrics.md.
/// Used at the end of `seatwin run` (in memory) and by `seatwin eval RUN_DIR` (from the files).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.h"
#include "render/ray_scene.h"
#include "scenarios/estimators.h"
#include "sim/dataset.h"
#include "sim/run_directory.h"

namespace seatwin::scenarios {

/// Reads est/*.tum, est/*_map.ply and the submap records of a run (what evaluation scores: the files, to
/// their precision).
EstimatorOutputs LoadEstimates(const std::filesystem::path& run_dir);

/// Reads est/submaps.csv and est/registrations.csv of a run, each when present, into `est` (submap_estimates,
/// submap_pings, submap_P_dr, registrations), with sim::CsvReader's checks: a refused field is an InputError
/// at file:line:col naming its column.
void LoadSubmapRecords(const std::filesystem::path& run_dir, EstimatorOutputs* est);

/// The estimates exactly as `LoadEstimates` would read back what `WriteEstimates` writes (trajectories and
/// submap records through their text, maps rounded to the PLY's float32), without touching the files.
EstimatorOutputs AsWritten(const EstimatorOutputs& est);

/// The DR side of `AsWritten` (dr, usbl, dr_map) and its SLAM side (slam, slam_map, submap estimates,
/// registrations): `AsWritten` is the two together.
EstimatorOutputs AsWrittenDeadReckoning(const EstimatorOutputs& est);
EstimatorOutputs AsWrittenSlam(const EstimatorOutputs& est);
/// The same, consuming `est`'s SLAM map (rounded in place).
EstimatorOutputs AsWrittenSlam(EstimatorOutputs&& est);

/// Writes est/dr.tum, est/slam.tum, est/usbl.tum (when present), est/submaps.csv, est/registrations.csv and
/// the maps into the run. With `write_maps` false the maps are only listed in `streams` (in the same
/// place): `EvaluateEstimates` writes them, with the truth distances, so writing them here is wasted.
void WriteEstimates(const sim::RunDirectory& run, const EstimatorOutputs& est, std::vector<std::string>* streams,
                    bool write_maps = true);

/// The wall a harbour scenario measures in its maps (eval/metrics.h).
using eval::WallProbe;

/// The probe of the first harbour object of a scenario's world, if any.
std::optional<WallProbe> HarbourWallProbe(const struct Scenario& scenario);

/// Scores the estimates against truth and writes est/{dr,slam}_map.ply (with each point's distance to the
/// true surface when `scene` is given). `bathymetric` = 2.5D (CBEE computed). Metrics go into `metrics`.
/// The two maps are scored on `threads` threads (0: the hardware's); the results do not depend on it.
void EvaluateEstimates(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                       const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                       std::vector<std::string>* streams, std::map<std::string, double>* metrics,
                       const std::optional<WallProbe>& wall = std::nullopt, int threads = 0);

/// The DR side of `EvaluateEstimates`: dr.* and usbl.* trajectory metrics, the DR map's metrics and
/// est/dr_map.ply, the DR wall. Needs no SLAM output (run while the SLAM finishes). Lists no stream.
/// `threads` 0: the hardware's; the results do not depend on it.
void EvaluateDeadReckoning(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                           const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                           std::map<std::string, double>* metrics, const std::optional<WallProbe>& wall, int threads);

/// The SLAM side: slam.* trajectory, submap NEES and pICP metrics, the SLAM map and est/slam_map.ply, the
/// SLAM wall. `EvaluateEstimates` = `EvaluateDeadReckoning` + `EvaluateSlam` (+ the maps' stream names).
void EvaluateSlam(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                  const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                  std::map<std::string, double>* metrics, const std::optional<WallProbe>& wall, int threads);

/// eval/registration_errors.csv: per registration that reached the χ² test, its error and its guess's error
/// against the true relative pose, and its NEES (eval/metrics.h `RegistrationError`). Written by
/// `EvaluateSlam` when there are submaps.
inline constexpr const char* kRegistrationErrorsCsv = "eval/registration_errors.csv";

/// What the truth-posed map is built from: the pings as recorded (sensors/mbes/pings.bin) and their truth
/// (truth/mbes_truth.bin).
struct MultibeamTruth {
  std::vector<sim::MbesPing> pings;
  std::vector<sim::MbesPingTruth> truths;
};

/// The two files of a run directory (or of a run being written), nullopt when either is absent.
std::optional<MultibeamTruth> LoadMultibeamTruth(const std::filesystem::path& dir);

/// The evaluation floor (docs/metrics.md): the truth-posed map of the submaps' soundings (eval/floor.h; the
/// submaps' ping ranges `submap_pings`, `min_range_m` as the submaps kept them), scored as the estimators'
/// maps are (points at float32): `truth_posed.*` map and wall metrics, then `slam.<metric>_excess_removed`
/// (@pre the dr.* and slam.* metrics are in `metrics`). Nothing when there are no ping ranges, or the
/// truth-posed map is not the same soundings as the estimators' map (its `map_submap_id` per point differs).
void EvaluateTruthPosed(const std::vector<std::array<std::uint64_t, 2>>& submap_pings,
                        const std::vector<int>& map_submap_id, const MultibeamTruth& mbes, double min_range_m,
                        const render::RayScene* scene, bool bathymetric, std::map<std::string, double>* metrics,
                        const std::optional<WallProbe>& wall, int threads);

/// The metrics map as the JSON of metrics.json (eval/metrics.h).
using eval::MetricsToJson;

}  // namespace seatwin::scenarios

namespace seatwin::scenarios {

/// `seatwin slam DATASET --out DIR`: runs the estimators on a run directory's measurements and beliefs
/// only (truth/ is never opened) and writes est/ into `out_dir` (atomically, with a manifest). `out_dir`
/// follows the output rule of sim/run_directory.h with the dataset as input: it is checked before the
/// dataset is read, may never be the dataset, hold it or lie inside it, and replaces a previous seatwin
/// run only with `overwrite`.
/// @throws sim::InputError when the dataset is incomplete or malformed, or the rule refuses `out_dir`.
EstimatorOutputs RunSlamOnDataset(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_dir,
                                  const std::string& seatwin_version, bool overwrite = false);

/// `seatwin eval RUN_DIR`: re-scores a finished run from its files (truth/, est/, scenario.resolved.yaml
/// for the true surface) and rewrites metrics.json and est/*_map.ply in place. Returns the metrics. The new
/// files are written first into a scratch `<run>.eval.partial/` beside the run (the output rule of
/// sim/run_directory.h, with the run as input; removed at the end, also on an error).
/// @throws sim::InputError when the run is incomplete or malformed, or the scratch folder is refused.
std::map<std::string, double> EvaluateRunDirectory(const std::filesystem::path& run_dir);

}  // namespace seatwin::scenarios
