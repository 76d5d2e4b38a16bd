#pragma once
/// @file
/// `seatwin sweep collect DIR`: every complete shard's metrics.json aggregated into
///   DIR/shards.csv  one row per shard: index, seed, the axis values, complete, then every metric;
///   DIR/sweep.csv   one row per (group, metric): axis, value, metric, n, mean, median, std, ci95_low,
///                   ci95_high (statistics.h; the bootstrap settings of the plan);
///   DIR/sweep.json  the same groups, plus the shard counts and the missing shards.
/// Groups: all shards (axis and value empty), then for each axis (in the plan's order) each of its values
/// (in the sweep file's order). Besides the metrics of metrics.json, each shard where both dr.X and slam.X
/// are finite, for X one of the headline metrics where lower is better (ate_rmse_m, rpe_rmse_m,
/// final_error_m, cbee, cells, grid_std_m, map_to_truth_mean_m, map_to_truth_p95_m), gets
/// `slam_beats_dr.X` = 1 when slam.X < dr.X, else 0: its mean is the fraction of shards where SLAM beats
/// DR. Likewise `nees_consistent.E` = 1 when the shard's mean NEES of estimate E (dr: the DR submap poses,
/// slam: the corrected ones, picp: the registrations; metrics.json `dr.nees_mean`, `slam.nees_mean`,
/// `slam.picp_nees_mean`) lies inside its own 95 % interval for a consistent estimator (`_lo95`, `_hi95`,
/// docs/metrics.md), else 0: its mean is the fraction of shards where E is consistent. A non-finite metric value is
/// left out of its statistics (n counts the values used). Numbers are written as the shortest text that reads back
/// exactly, so the files are a pure function of the shards' metrics.json and the plan (no time stamps, no paths).

#include <map>
#include <string>
#include <vector>

#include "sweeps/plan.h"
#include "sweeps/statistics.h"

namespace seatwin::sweeps {

/// One shard's metrics (empty when the shard is not complete).
struct ShardMetrics {
  bool complete = false;
  std::map<std::string, double> metrics;
};

struct CollectedGroup {
  std::string axis;   ///< "" for all shards
  std::string value;  ///< the axis value's text
  std::map<std::string, SampleSummary> metrics;
};

struct Collected {
  int shard_count = 0;
  std::vector<int> missing;  ///< shards without a complete run
  std::vector<CollectedGroup> groups;
};

/// The statistics of given shard metrics (`metrics[i]` is plan shard i's). Pure.
Collected Aggregate(const Plan& plan, const std::vector<ShardMetrics>& metrics);

/// Reads every shard's metrics.json (complete shards only). @throws sim::InputError for a malformed one.
std::vector<ShardMetrics> ReadShardMetrics(const Plan& plan);

std::string SweepCsv(const Collected& c);
std::string SweepJson(const Plan& plan, const Collected& c);
std::string ShardsCsv(const Plan& plan, const std::vector<ShardMetrics>& metrics);

/// Reads, aggregates and writes DIR/shards.csv, DIR/sweep.csv and DIR/sweep.json; returns the result.
Collected CollectSweep(const Plan& plan);

/// Draws DIR/report/ (PNG per metric against each axis with the 95 % intervals, index.html) with
/// sweeps/plot_sweep.py under /usr/bin/python3; returns "" or what went wrong.
std::string RenderSweepReport(const Plan& plan);

}  // namespace seatwin::sweeps
