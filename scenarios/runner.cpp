#include "scenarios/runner.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "sim/dataset.h"
#include "sim/time.h"

namespace seatwin::scenarios {

namespace {

std::string MetricsToJson(const std::map<std::string, double>& metrics) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : metrics) j[k] = v;
  return j.dump(2) + "\n";
}

}  // namespace

std::vector<ExpectationResult> CheckExpectations(const std::vector<Expectation>& expect,
                                                 const std::map<std::string, double>& metrics) {
  std::vector<ExpectationResult> out;
  for (const auto& e : expect) {
    ExpectationResult r;
    r.expectation = e;
    const auto it = metrics.find(e.metric);
    if (it == metrics.end()) {
      r.metric_missing = true;
      r.message = e.metric + " is not among the run's metrics";
      out.push_back(r);
      continue;
    }
    r.value = it->second;
    r.passed = std::isfinite(r.value);
    std::string msg = e.metric + " = " + sim::FormatDouble(r.value);
    if (e.below) {
      r.passed = r.passed && r.value < *e.below;
      msg += " < " + sim::FormatDouble(*e.below);
    }
    if (e.above) {
      r.passed = r.passed && r.value > *e.above;
      msg += " > " + sim::FormatDouble(*e.above);
    }
    if (!e.below_ratio_of.empty()) {
      const auto other = metrics.find(e.below_ratio_of);
      if (other == metrics.end()) {
        r.passed = false;
        r.metric_missing = true;
        msg += "; " + e.below_ratio_of + " is not among the run's metrics";
      } else {
        const double bound = e.ratio * other->second;
        r.passed = r.passed && r.value < bound;
        msg += " < " + sim::FormatDouble(e.ratio) + " × " + e.below_ratio_of + " (" + sim::FormatDouble(bound) + ")";
      }
    }
    r.message = msg;
    out.push_back(r);
  }
  return out;
}

RunResult Run(const Scenario& scenario_in, const RunOptions& options, sim::Diagnostics* diagnostics) {
  Scenario scenario = scenario_in;
  if (options.seed) scenario.random_seed = *options.seed;
  const auto progress = [&](double f, const std::string& stage) {
    if (options.progress) options.progress(f, stage);
  };
  sim::RunDirectory run(options.out_dir);
  sim::Manifest manifest;
  manifest.seatwin_version = options.seatwin_version;
  manifest.source_revision = options.source_revision;
  manifest.random_seed = scenario.random_seed;
  manifest.scenario_name = scenario.name;
  manifest.created_utc = options.created_utc;

  // 0 the resolved scenario, so the run can be reproduced
  run.WriteText("scenario.resolved.yaml", SaveScenario(scenario));
  manifest.streams.push_back("scenario.resolved.yaml");

  // 2 truth: the vehicle's trajectory at the truth rate
  progress(0.0, "truth");
  const sim::Schedule truth_schedule(scenario.truth_rate_hz);
  const std::int64_t n_truth = truth_schedule.TickCount(sim::SecondsToNs(scenario.duration_s));
  std::vector<sim::TrajectorySample> truth;
  truth.reserve(static_cast<std::size_t>(n_truth));
  for (std::int64_t k = 0; k < n_truth; ++k) {
    sim::TrajectorySample s;
    s.t_ns = truth_schedule.TickTime(k);
    truth.push_back(s);
    if (k % 1000 == 0) progress(0.9 * static_cast<double>(k) / static_cast<double>(n_truth), "truth");
  }
  run.WriteText("truth/trajectory.tum", sim::TrajectoryToTum(truth));
  run.WriteText("truth/velocity.csv", sim::VelocitiesToCsv(truth));
  manifest.streams.push_back("truth/trajectory.tum");
  manifest.streams.push_back("truth/velocity.csv");

  // 5 evaluation and expectations
  RunResult result;
  result.metrics["truth.samples"] = static_cast<double>(truth.size());
  run.WriteText("metrics.json", MetricsToJson(result.metrics));
  manifest.streams.push_back("metrics.json");
  result.expectations = CheckExpectations(scenario.expect, result.metrics);

  // 6 report hook, manifest last, then the atomic rename
  if (options.before_commit) options.before_commit(run.partial_dir());
  manifest.warnings = diagnostics ? diagnostics->Counts() : std::map<std::string, std::int64_t>{};
  manifest.complete = true;
  run.WriteText("manifest.json", sim::ManifestToJson(manifest));
  run.Commit();
  progress(1.0, "done");
  result.run_dir = run.final_dir();
  return result;
}

}  // namespace seatwin::scenarios
