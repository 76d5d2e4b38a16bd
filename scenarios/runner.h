#pragma once
/// @file
/// The run loop: scenario → run directory (docs/dataset.md), as stage calls on one screen (`Run`):
///   0 the run directory, checked first, and the resolved scenario
///   0m a scenario with a `manipulator:` section runs a manipulator episode instead of stages 1–5
///      (scenarios/manip_run.h: its own world, arm, scanner and planner), then its expectations and 6
///   1 the world and its ray scene
///   4 the online estimators started (scenarios/online_estimator.h: `EstimatorWorker`, the one place where
///     the run's estimation is concurrent, its invariants written there)
///   2–3 the mission flown through the dynamics, every sensor sampled on its schedule (scenarios/sensing.h;
///     the multibeam traced on its own threads meanwhile), the records fed to the estimators as they come
///   4–5 the estimators finished and scored against truth: the DR side while the SLAM finishes and the
///     dataset is written, then est/ and the SLAM side
///   5 the run-level metrics and the expectations
///   6 metrics.json, the report hook, the manifest last, then the atomic commit
///
/// Threads only change speed: every random draw is a pure function of (seed, stream, index), parallel
/// work writes results by index, and the estimators see the records in the dataset's merge order, so a run
/// is byte-identical at any thread count.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/preflight.h"
#include "scenarios/scenario.h"
#include "sim/diagnostics.h"

namespace seatwin::scenarios {

/// Called with the fraction done in [0, 1] and the current stage's name (for a progress bar).
using ProgressFn = std::function<void(double fraction, const std::string& stage)>;

struct RunOptions {
  std::filesystem::path out_dir;  ///< the finished run lands here (written as <out>.partial first)
  /// May replace a previous seatwin run at out_dir; any other non-empty folder is refused (sim/run_directory.h).
  bool overwrite = false;
  /// What the run reads besides the scenario's glTF assets (which Run adds): the scenario file. out_dir may
  /// not be, hold or lie inside one of them.
  std::vector<std::filesystem::path> inputs;
  std::optional<std::uint64_t> seed;  ///< overrides scenario.random_seed
  int threads = 1;                    ///< worker threads (≥ 1)
  std::string seatwin_version;        ///< recorded in manifest.json
  std::string source_revision;        ///< recorded in manifest.json
  std::string created_utc;            ///< timestamp recorded in manifest.json
  ProgressFn progress;                ///< optional
  PreflightOptions preflight;         ///< the checks run before anything is written (scenarios/preflight.h)
  /// Called with the partial run directory after everything else is written and before the manifest
  /// and the commit: the tool renders report/ here (so a report is part of the atomic run).
  std::function<void(const std::filesystem::path& partial_dir)> before_commit;
};

/// The outcome of one expectation.
struct ExpectationResult {
  Expectation expectation;
  bool passed = false;
  bool metric_missing = false;
  double value = 0.0;
  std::string message;  ///< e.g. "slam.ate_rmse_m = 0.41 < 0.6 × dr.ate_rmse_m = 0.52"
};

struct RunResult {
  std::filesystem::path run_dir;
  std::map<std::string, double> metrics;
  std::vector<ExpectationResult> expectations;
  bool all_expectations_passed() const {
    for (const auto& e : expectations)
      if (!e.passed) return false;
    return true;
  }
};

/// Runs a scenario end to end and commits its run directory. out_dir is checked before anything else
/// (the output rule of sim/run_directory.h); an error leaves no partial folder behind.
/// @throws sim::InputError for bad input discovered while setting up (assets, impossible configs) and for an
/// out_dir the output rule refuses.
RunResult Run(const Scenario& scenario, const RunOptions& options, sim::Diagnostics* diagnostics);

/// Checks expectations against a metrics map (pure; used by Run and by `seatwin eval`).
std::vector<ExpectationResult> CheckExpectations(const std::vector<Expectation>& expect,
                                                 const std::map<std::string, double>& metrics);

}  // namespace seatwin::scenarios
