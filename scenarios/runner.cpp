#include "scenarios/runner.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "render/ray_scene.h"
#include "scenarios/estimators.h"
#include "scenarios/evaluation.h"
#include "scenarios/sensing.h"
#include "sim/ply.h"
#include "scenes/world_config.h"
#include "sim/dataset.h"
#include "sim/time.h"
#include "vehicle/simulator.h"

#include <algorithm>
#include <memory>

namespace seatwin::scenarios {

namespace {

std::string MetricsToJson(const std::map<std::string, double>& metrics) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : metrics) j[k] = v;
  return j.dump(2) + "\n";
}

}  // namespace

namespace {

void WriteEstimates(const sim::RunDirectory& run, const EstimatorOutputs& est, std::vector<std::string>* streams) {
  const auto put = [&](const std::string& rel, const std::string& content) {
    run.WriteText(rel, content);
    streams->push_back(rel);
  };
  put("est/dr.tum", sim::TrajectoryToTum(est.dr));
  put("est/slam.tum", sim::TrajectoryToTum(est.slam));
  if (!est.usbl.empty()) put("est/usbl.tum", sim::TrajectoryToTum(est.usbl));
}

// a map as PLY: x y z in W, submap id, and (when known) the distance to the true surface
std::string MapPly(const MapCloud& map, const std::vector<double>* truth_dist, const std::string& what) {
  sim::PlyTable t;
  std::vector<float> x, y, z, d;
  for (const auto& p : map.p_W)
    x.push_back(static_cast<float>(p.x())), y.push_back(static_cast<float>(p.y())), z.push_back(static_cast<float>(p.z()));
  t.float_columns = {{"x", x}, {"y", y}, {"z", z}};
  if (truth_dist) {
    for (double v : *truth_dist) d.push_back(static_cast<float>(v));
    t.float_columns.push_back({"truth_dist_m", d});
  }
  t.int_columns = {{"submap", map.submap_id}};
  return sim::PlyToBinary(t, {"seatwin " + what + " in W (NED, m)"});
}

void EvaluateEstimates(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                       const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                       std::vector<std::string>* streams, std::map<std::string, double>* metrics) {
  auto& m = *metrics;
  // trajectories
  const auto traj = [&](const std::string& name, const std::vector<sim::TrajectorySample>& t) {
    if (t.empty()) return;
    const TrajectoryErrors e = EvaluateTrajectory(t, truth);
    m[name + ".ate_rmse_m"] = e.ate_rmse_m;
    m[name + ".ate_mean_m"] = e.ate_mean_m;
    m[name + ".ate_median_m"] = e.ate_median_m;
    m[name + ".ate_max_m"] = e.ate_max_m;
    m[name + ".rpe_rmse_m"] = e.rpe_rmse_m;
    m[name + ".final_error_m"] = e.final_error_m;
  };
  traj("dr", est.dr);
  traj("slam", est.slam);
  traj("usbl", est.usbl);
  m["slam.submaps"] = static_cast<double>(est.submaps.size());
  m["slam.registrations_attempted"] = est.registrations_attempted;
  m["slam.registrations_accepted"] = est.registrations_accepted;
  // maps: consistency and distance to the true surface
  ConsistencyOptions options;
  options.compute_cbee = bathymetric;
  const auto map_metrics = [&](const std::string& name, const MapCloud& map) {
    if (map.p_W.empty()) return;
    const ConsistencyMetrics c = EvaluateConsistency(map, options);
    if (bathymetric) {
      m[name + ".cbee"] = c.cbee_rms_m;
      m[name + ".cbee_cells"] = c.cbee_cells;
    }
    m[name + ".cells"] = c.cells_3d;
    m[name + ".grid_std_m"] = c.grid_std_mean_m;
    std::vector<double> dist;
    if (scene) {
      dist.reserve(map.p_W.size());
      for (const auto& p : map.p_W) {
        const render::ClosestPoint cp = scene->Closest(p, 50.0);
        dist.push_back(cp.valid ? cp.distance_m : 50.0);
      }
      const MapToTruth mt = EvaluateMapToTruth(map, [&, i = std::size_t{0}](const Eigen::Vector3d&) mutable {
        return dist[i++];
      });
      m[name + ".map_to_truth_mean_m"] = mt.mean_m;
      m[name + ".map_to_truth_median_m"] = mt.median_m;
      m[name + ".map_to_truth_p95_m"] = mt.p95_m;
    }
    run.WriteText("est/" + name + "_map.ply", MapPly(map, scene ? &dist : nullptr, name + " map"));
    streams->push_back("est/" + name + "_map.ply");
  };
  map_metrics("dr", est.dr_map);
  map_metrics("slam", est.slam_map);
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

  // 1 the world and its ray scene
  progress(0.0, "world");
  const scenes::Scene scene = scenes::BuildWorld(scenario.world, scenario.random_seed, "", diagnostics);
  std::unique_ptr<render::RayScene> ray_scene;
  if (!scene.objects.empty()) ray_scene = render::RayScene::Build(scene);

  // 2 fly the mission through the dynamics, recording the truth
  vehicle::Simulator vehicle_sim(scenario.vehicle, scenario.mission, scenario.current,
                                 scene.objects.empty() ? nullptr : &scene, scenario.random_seed);
  SensorSuite sensors(scenario.sensors, scenario.random_seed);
  sensors.SetInitialPosition(scenario.mission.start.translation_m);  // the launch point, as a surface fix
  const sim::TimeNs t_end_ns = sim::SecondsToNs(scenario.duration_s);
  std::vector<sim::TrajectorySample> truth;
  for (std::int64_t k = 0;; ++k) {
    const sim::TrajectorySample x = vehicle_sim.truth();
    if (k % scenario.truth_decimation == 0) truth.push_back(x);
    // 3 every sensor whose next sample is due
    sensors.SampleDue(x, ray_scene.get(), options.threads, diagnostics);
    if (x.t_ns >= t_end_ns || (scenario.stop_at_mission_end && vehicle_sim.mission_complete())) break;
    vehicle_sim.Step();
    if (k % 2000 == 0) progress(0.05 + 0.6 * sim::NsToSeconds(x.t_ns) / std::max(1e-9, scenario.duration_s), "vehicle");
  }
  if (!vehicle_sim.mission_complete())
    if (diagnostics) diagnostics->Warn("run.mission_incomplete", "duration_s ended the run before the mission");
  run.WriteText("truth/trajectory.tum", sim::TrajectoryToTum(truth));
  run.WriteText("truth/velocity.csv", sim::VelocitiesToCsv(truth));
  manifest.streams.push_back("truth/trajectory.tum");
  manifest.streams.push_back("truth/velocity.csv");
  sensors.Write(run, &manifest.streams);

  // 4 the estimators, fed only measurements and beliefs (as `seatwin slam` would read them back)
  RunResult result;
  if (!sensors.pings().empty()) {
    progress(0.8, "slam");
    EstimatorConfig est_config;
    est_config.pan_tilt = scenario.sensors.mbes && scenario.sensors.mbes->model.pan_tilt.enabled;
    const EstimatorOutputs est = RunEstimators(sensors.AsDataset(), est_config);
    WriteEstimates(run, est, &manifest.streams);
    // 5 evaluation against truth
    progress(0.9, "evaluate");
    EvaluateEstimates(est, truth, ray_scene.get(), !est_config.pan_tilt, run, &manifest.streams, &result.metrics);
  }

  // 5 run-level metrics and expectations
  result.metrics["truth.samples"] = static_cast<double>(truth.size());
  result.metrics["truth.duration_s"] = truth.empty() ? 0.0 : sim::NsToSeconds(truth.back().t_ns);
  result.metrics["vehicle.cross_track_rms_m"] = vehicle_sim.tracking().CrossTrackRms();
  result.metrics["vehicle.vertical_rms_m"] = vehicle_sim.tracking().VerticalRms();
  result.metrics["vehicle.mission_complete"] = vehicle_sim.mission_complete() ? 1.0 : 0.0;
  run.WriteText("metrics.json", MetricsToJson(result.metrics));
  manifest.streams.push_back("metrics.json");
  result.expectations = CheckExpectations(scenario.expect, result.metrics);

  // 6 report hook, manifest last, then the atomic rename
  manifest.warnings = diagnostics ? diagnostics->Counts() : std::map<std::string, std::int64_t>{};
  run.WriteText("manifest.json", sim::ManifestToJson(manifest));  // provisional (complete: false)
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
