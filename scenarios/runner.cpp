#include "scenarios/runner.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <future>
#include <exception>
#include <memory>
#include <optional>

#include "render/ray_scene.h"
#include "scenarios/estimators.h"
#include "scenarios/online_estimator.h"
#include "scenarios/run_eval.h"
#include "scenarios/sensing.h"
#include "scenes/world_config.h"
#include "sim/dataset.h"
#include "sim/run_directory.h"
#include "sim/time.h"
#include "vehicle/simulator.h"

namespace seatwin::scenarios {

namespace {
// records that go to the online estimators at once when no ping came with them (a ping releases records)
constexpr std::size_t kFeedRecords = 512;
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
  Preflight(scenario, options.preflight);  // everything refusable, before the run directory exists
  const auto progress = [&](double f, const std::string& stage) {
    if (options.progress) options.progress(f, stage);
  };
  sim::OutputPolicy output;
  output.overwrite = options.overwrite;
  output.inputs = options.inputs;
  for (const auto& object : scenario.world.objects)
    if (object.gltf) output.inputs.emplace_back(*object.gltf);
  sim::RunDirectory run(options.out_dir, output);  // (destroyed uncommitted on an error: removes its partial)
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
  // 4 the estimators, online: fed only measurements and beliefs (as `seatwin slam` would read them back)
  // while sensing goes on, on their own thread when threads allow; they count only if pings came (a setup
  // error is kept for then too)
  const EstimatorConfig est_config = EstimatorConfigFrom(
      scenario.slam, scenario.sensors.mbes && scenario.sensors.mbes->model.pan_tilt.enabled);
  std::unique_ptr<EstimatorWorker> estimators;
  std::exception_ptr estimator_setup_error;
  if (ray_scene && scenario.sensors.mbes) {
    try {
      estimators = std::make_unique<EstimatorWorker>(
          std::make_unique<OnlineEstimator>(sensors.NominalCalibration(), est_config, scenario.sensors.usbl.has_value()),
          /*threaded=*/options.threads >= 2);
    } catch (...) {
      estimator_setup_error = std::current_exception();
    }
  }
  const auto feed = [&] {
    RecordBatch batch;
    sensors.TakeNewRecords(&batch);
    estimators->Feed(std::move(batch));
  };
  const sim::TimeNs t_end_ns = sim::SecondsToNs(scenario.duration_s);
  std::vector<sim::TrajectorySample> truth;
  for (std::int64_t k = 0;; ++k) {
    const sim::TrajectorySample x = vehicle_sim.truth();
    if (k % scenario.truth_decimation == 0) truth.push_back(x);
    // 3 every sensor whose next sample is due; new pings (or many records) go to the estimators
    sensors.SampleDue(x, ray_scene.get(), options.threads, diagnostics);
    if (estimators && (sensors.new_pings() > 0 || sensors.new_records() >= kFeedRecords)) feed();
    if (x.t_ns >= t_end_ns || (scenario.stop_at_mission_end && vehicle_sim.mission_complete())) break;
    vehicle_sim.Step();
    if (k % 2000 == 0) progress(0.05 + 0.6 * sim::NsToSeconds(x.t_ns) / std::max(1e-9, scenario.duration_s), "vehicle");
  }
  sensors.FinishSampling(diagnostics);
  if (estimators) feed();  // the rest, every stream closed
  if (!vehicle_sim.mission_complete())
    if (diagnostics) diagnostics->Warn("run.mission_incomplete", "duration_s ended the run before the mission");
  // the truth and the dataset files, written on their own thread while the estimators finish (when threads
  // allow); the stream list keeps its order
  const std::string truth_tum = sim::TrajectoryToTum(truth);
  manifest.streams.push_back("truth/trajectory.tum");
  manifest.streams.push_back("truth/velocity.csv");
  const std::size_t sensor_streams_at = manifest.streams.size();
  std::vector<std::string> sensor_streams;
  const auto write_dataset = [&] {
    run.WriteText("truth/trajectory.tum", truth_tum);
    run.WriteText("truth/velocity.csv", sim::VelocitiesToCsv(truth));
    sensors.Write(run, &sensor_streams);
  };
  std::future<void> writer;
  if (options.threads >= 2 && !sensors.pings().empty())
    writer = std::async(std::launch::async, write_dataset);
  else
    write_dataset();

  RunResult result;
  if (!sensors.pings().empty()) {
    progress(0.8, "slam");
    // (scored as read back from the files, so `seatwin eval` on the run gives the same numbers)
    const auto truth_as_written = sim::TrajectoryFromTum(truth_tum, "truth");
    const bool bathymetric = !est_config.pan_tilt;
    const std::optional<WallProbe> wall = HarbourWallProbe(scenario);
    EstimatorOutputs dr_written, est;
    std::map<std::string, double> dr_metrics;
    std::future<void> dr_eval;  // (after what it reads: destroyed, so joined, first)
    try {
      if (estimator_setup_error) std::rethrow_exception(estimator_setup_error);
      // 5a the DR side scored while the SLAM finishes (it needs no SLAM result)
      dr_written = AsWrittenDeadReckoning(estimators->WaitDeadReckoning());
      const auto eval_dr = [&](int threads) {
        EvaluateDeadReckoning(dr_written, truth_as_written, ray_scene.get(), bathymetric, run, &dr_metrics, wall,
                              threads);
      };
      if (options.threads >= 2)
        dr_eval = std::async(std::launch::async, eval_dr, std::max(1, options.threads - 1));
      else
        eval_dr(1);
      est = estimators->Finish();
      // (the maps are written once, by the evaluation, with their truth distances)
      WriteEstimates(run, est, &manifest.streams, /*write_maps=*/false);
      result.metrics["slam.submaps"] = static_cast<double>(est.submaps.size());
      result.metrics["slam.registrations_attempted"] = est.registrations_attempted;
      result.metrics["slam.registrations_accepted"] = est.registrations_accepted;
      // 5b the SLAM side
      progress(0.9, "evaluate");
      EvaluateSlam(AsWrittenSlam(std::move(est)), truth_as_written, ray_scene.get(), bathymetric, run, &result.metrics, wall,
                   options.threads);
      if (dr_eval.valid()) dr_eval.get();
      // the dataset files last: they need nothing of the estimates (and the estimates nothing of them)
      if (writer.valid()) writer.get();
    } catch (...) {
      // no thread left writing into the run
      if (dr_eval.valid()) dr_eval.wait();
      if (writer.valid()) writer.wait();
      throw;
    }
    for (const auto& [k, v] : dr_metrics) result.metrics[k] = v;
  }
  manifest.streams.insert(manifest.streams.begin() + static_cast<std::ptrdiff_t>(sensor_streams_at),
                          sensor_streams.begin(), sensor_streams.end());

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
  if (std::filesystem::is_directory(run.partial_dir() / "report")) {
    std::vector<std::string> report_files;
    for (const auto& f : std::filesystem::directory_iterator(run.partial_dir() / "report"))
      report_files.push_back("report/" + f.path().filename().string());
    std::sort(report_files.begin(), report_files.end());  // directory order is not deterministic
    manifest.streams.insert(manifest.streams.end(), report_files.begin(), report_files.end());
  }
  manifest.warnings = diagnostics ? diagnostics->Counts() : std::map<std::string, std::int64_t>{};
  manifest.complete = true;
  run.WriteText("manifest.json", sim::ManifestToJson(manifest));
  run.Commit();
  progress(1.0, "done");
  result.run_dir = run.final_dir();
  return result;
}

}  // namespace seatwin::scenarios
