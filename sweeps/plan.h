#pragma once
/// @file
/// A planned sweep on disk (`seatwin sweep plan SWEEP.yaml --out DIR`):
///     DIR/plan.json                    the axes, seeds and the shard list (index, seed, axis values)
///     DIR/sweep.yaml                   a copy of the sweep file
///     DIR/scenarios/shard-NNNN.yaml    shard i's resolved scenario (NNNN = i, at least 4 digits)
///     DIR/runs/shard-NNNN/             shard i's run directory (written by `seatwin run`; complete when its
///                                      manifest.json says `"complete": true`, sim/run_directory.h)
///     DIR/logs/shard-NNNN.log          the output of shard i's runs
/// Every path inside DIR is derived from DIR and i, so DIR may be read at another mount point (a cluster
/// node); the shard scenarios name their assets by absolute paths (a shared file system keeps them).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sweeps/sweep_file.h"

namespace seatwin::sweeps {

struct PlannedShard {
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> values;  ///< one per Plan::axis_keys
};

struct Plan {
  std::filesystem::path dir;           ///< absolute
  std::vector<std::string> axis_keys;  ///< in the documented order (sweep_file.h)
  std::vector<PlannedShard> shards;
  StatisticsSettings statistics;
  /// Whether each shard renders its own run report (report/, 2–3 CPU-s a shard); `sweep plan --no-report`
  /// turns it off for every driver (local, Slurm, Kubernetes: they all read the plan).
  bool shard_reports = true;

  std::string ShardName(int i) const;  ///< "shard-0007"
  std::filesystem::path ScenarioPath(int i) const;
  std::filesystem::path RunPath(int i) const;
  std::filesystem::path LogPath(int i) const;
};

/// Expands `sweep` into `dir` (which must not exist or be an empty folder). Returns the plan.
/// @throws sim::InputError for a non-empty `dir` or a refused combination (sweep_file.h).
Plan WritePlan(const SweepFile& sweep, const std::string& sweep_text, const std::filesystem::path& dir,
               bool shard_reports = true);

/// Reads DIR/plan.json. @throws sim::InputError when it is missing or malformed.
Plan ReadPlan(const std::filesystem::path& dir);

/// Whether shard i's run directory holds a manifest with `"complete": true`. Never throws.
bool ShardComplete(const Plan& plan, int i);

/// The arguments of `seatwin …` that run shard i: run SCENARIO --out RUN --threads 1 --quiet (and
/// --overwrite when an incomplete seatwin run directory is in the way, --no-report unless shard_reports).
std::vector<std::string> ShardRunArguments(const Plan& plan, int i);

}  // namespace seatwin::sweeps
