#include "scenarios/runner.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>

#include "render/ray_scene.h"
#include "scenarios/estimators.h"
#include "scenarios/laser_dead_reckoning.h"
#include "scenarios/manip_run.h"
#include "scenarios/online_estimator.h"
#include "scenarios/run_eval.h"
#include "scenarios/sensing.h"
#include "scenes/world_config.h"
#include "sim/dataset.h"
#include "sim/run_directory.h"
#include "sim/time.h"
#include "vehicle/simulator.h"

namespace seatwin::scenarios {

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

namespace {

// records that go to the online estimators at once when no ping came with them (a ping releases records)
constexpr std::size_t kFeedRecords = 512;

using Progress = std::function<void(double fraction, const std::string& stage)>;

// 0 / 6: the run directory being written (checked against the output rule first) and its manifest, whose
// stream list is kept in writing order
class RunOutput {
 public:
  RunOutput(const Scenario& scenario, const RunOptions& options) : dir_(options.out_dir, PolicyOf(scenario, options)) {
    manifest_.seatwin_version = options.seatwin_version;
    manifest_.source_revision = options.source_revision;
    manifest_.random_seed = scenario.random_seed;
    manifest_.scenario_name = scenario.name;
    manifest_.created_utc = options.created_utc;
    // the resolved scenario, so the run can be reproduced
    Text("scenario.resolved.yaml", SaveScenario(scenario));
  }
  const sim::RunDirectory& dir() const { return dir_; }
  std::vector<std::string>* streams() { return &manifest_.streams; }
  void Text(const std::string& rel, const std::string& content) {
    dir_.WriteText(rel, content);
    manifest_.streams.push_back(rel);
  }
  // the metrics, the report hook, the manifest last, then the atomic rename
  std::filesystem::path Commit(const std::map<std::string, double>& metrics, const RunOptions& options,
                               sim::Diagnostics* diagnostics);

 private:
  static sim::OutputPolicy PolicyOf(const Scenario& scenario, const RunOptions& options) {
    sim::OutputPolicy output;
    output.overwrite = options.overwrite;
    output.inputs = options.inputs;
    for (const auto& object : scenario.world.objects)
      if (object.gltf) output.inputs.emplace_back(*object.gltf);
    return output;
  }
  sim::RunDirectory dir_;  // (destroyed uncommitted on an error: removes its partial folder)
  sim::Manifest manifest_;
};

std::filesystem::path RunOutput::Commit(const std::map<std::string, double>& metrics, const RunOptions& options,
                                        sim::Diagnostics* diagnostics) {
  Text("metrics.json", MetricsToJson(metrics));
  const auto warnings = [&] { return diagnostics ? diagnostics->Counts() : std::map<std::string, std::int64_t>{}; };
  manifest_.warnings = warnings();
  dir_.WriteText("manifest.json", sim::ManifestToJson(manifest_));  // provisional (complete: false)
  if (options.before_commit) options.before_commit(dir_.partial_dir());
  if (std::filesystem::is_directory(dir_.partial_dir() / "report")) {
    std::vector<std::string> report_files;
    for (const auto& f : std::filesystem::directory_iterator(dir_.partial_dir() / "report"))
      report_files.push_back("report/" + f.path().filename().string());
    std::sort(report_files.begin(), report_files.end());  // directory order is not deterministic
    manifest_.streams.insert(manifest_.streams.end(), report_files.begin(), report_files.end());
  }
  manifest_.warnings = warnings();
  manifest_.complete = true;
  dir_.WriteText("manifest.json", sim::ManifestToJson(manifest_));
  dir_.Commit();
  return dir_.final_dir();
}

// 1: the world and its ray scene (none in open water)
struct World {
  scenes::Scene scene;
  std::unique_ptr<render::RayScene> rays;
};

World BuildWorldOf(const Scenario& scenario, sim::Diagnostics* diagnostics) {
  World w{scenes::BuildWorld(scenario.world, scenario.random_seed, "", diagnostics), nullptr};
  if (!w.scene.objects.empty()) w.rays = render::RayScene::Build(w.scene);
  return w;
}

// 4: the online estimators, fed only measurements and beliefs (as `seatwin slam` would read them back)
// while sensing goes on; only with a multibeam over a scene. A setup error is kept for when pings need
// the estimators (a run without pings has no estimates to make).
struct Estimators {
  EstimatorConfig config;
  std::unique_ptr<EstimatorWorker> worker;
  std::exception_ptr setup_error;
};

Estimators StartEstimators(const Scenario& scenario, const World& world, const SensorSuite& sensors, int threads) {
  Estimators e;
  const bool pan_tilt = scenario.sensors.mbes && scenario.sensors.mbes->model.pan_tilt.enabled;
  e.config = EstimatorConfigFrom(scenario.slam, pan_tilt);
  if (!world.rays || !scenario.sensors.mbes) return e;
  try {
    auto online = std::make_unique<OnlineEstimator>(sensors.NominalCalibration(), e.config,
                                                    scenario.sensors.usbl.has_value());
    e.worker = std::make_unique<EstimatorWorker>(std::move(online), /*threaded=*/threads >= 2);
  } catch (...) {
    e.setup_error = std::current_exception();
  }
  return e;
}

// 2–3: what the flight leaves: the truth at the truth rate and the vehicle's tracking figures
struct Flight {
  std::vector<sim::TrajectorySample> truth;
  double cross_track_rms_m = 0.0, vertical_rms_m = 0.0;
  bool mission_complete = false;
};

// 2–3: the mission flown through the dynamics, every sensor sampled when due; new pings (or many records)
// go to the estimators as they come
Flight Fly(const Scenario& scenario, const World& world, SensorSuite* sensors, EstimatorWorker* estimators,
           const Progress& progress, sim::Diagnostics* diagnostics) {
  vehicle::Simulator vehicle(scenario.vehicle, scenario.mission, scenario.current,
                             world.scene.objects.empty() ? nullptr : &world.scene, scenario.random_seed);
  const sim::TimeNs t_end_ns = sim::SecondsToNs(scenario.duration_s);
  Flight f;
  for (std::int64_t k = 0;; ++k) {
    const sim::TrajectorySample x = vehicle.truth();
    if (k % scenario.truth_decimation == 0) f.truth.push_back(x);
    sensors->SampleDue(x, diagnostics);
    if (estimators && (sensors->new_records(sim::RecordKind::kPing) > 0 || sensors->new_records() >= kFeedRecords)) {
      RecordBatch batch;
      sensors->TakeNewRecords(&batch);
      estimators->Feed(std::move(batch));
    }
    if (x.t_ns >= t_end_ns || (scenario.stop_at_mission_end && vehicle.mission_complete())) break;
    vehicle.Step();
    if (k % 2000 == 0) progress(0.05 + 0.6 * sim::NsToSeconds(x.t_ns) / std::max(1e-9, scenario.duration_s), "vehicle");
  }
  sensors->FinishSampling(diagnostics);
  if (!vehicle.mission_complete() && diagnostics)
    diagnostics->Warn("run.mission_incomplete", "duration_s ended the run before the mission");
  f.cross_track_rms_m = vehicle.tracking().CrossTrackRms();
  f.vertical_rms_m = vehicle.tracking().VerticalRms();
  f.mission_complete = vehicle.mission_complete();
  return f;
}

// the truth and the dataset files (sensors/, truth/, calib/)
void WriteDataset(const std::string& truth_tum, const Flight& flight, const SensorSuite& sensors, RunOutput* out) {
  out->Text("truth/trajectory.tum", truth_tum);
  out->Text("truth/velocity.csv", sim::VelocitiesToCsv(flight.truth));
  sensors.Write(out->dir(), out->streams());
}

// 4–5: the estimators' tail and the scores, against the truth as written (so `seatwin eval` on the run gives
// the same numbers): the input ended, the DR side scored by the worker while the SLAM finishes and this
// thread writes the dataset; then est/ and the SLAM side. Without pings: the dataset only.
void EstimateAndScore(const Scenario& scenario, const World& world, const Flight& flight, SensorSuite* sensors,
                      Estimators* est, int threads, const Progress& progress, RunOutput* out,
                      std::map<std::string, double>* metrics) {
  const std::string truth_tum = sim::TrajectoryToTum(flight.truth);
  if (sensors->records(sim::RecordKind::kPing) == 0 || !(est->worker || est->setup_error)) {
    WriteDataset(truth_tum, flight, *sensors, out);
    // a laser run without multibeam: its DR and DR map from the files as written (scenarios/laser_dead_reckoning.h)
    if (sensors->records(sim::RecordKind::kPing) == 0 && sensors->records(sim::RecordKind::kLaserStripes) > 0)
      EvaluateLaserDeadReckoning(out->dir(), sim::TrajectoryFromTum(truth_tum, "truth"), world.rays.get(), threads,
                                 out->streams(), metrics);
    return;
  }
  if (est->setup_error) std::rethrow_exception(est->setup_error);
  progress(0.8, "slam");
  const auto truth = sim::TrajectoryFromTum(truth_tum, "truth");
  const bool bathymetric = !est->config.pan_tilt;
  const std::optional<WallProbe> wall = HarbourWallProbe(scenario);
  std::map<std::string, double> dr_metrics;
  RecordBatch last;
  sensors->TakeNewRecords(&last);  // the rest, every stream closed
  est->worker->EndInput(std::move(last), [&](const EstimatorOutputs& dr) {
    EvaluateDeadReckoning(AsWrittenDeadReckoning(dr), truth, world.rays.get(), bathymetric, out->dir(), &dr_metrics,
                          wall, std::max(1, threads - 1));
  });
  EstimatorOutputs e;
  try {
    WriteDataset(truth_tum, flight, *sensors, out);
    e = est->worker->Finish();
  } catch (...) {
    est->worker.reset();  // (joins the worker, so no task is left reading these locals)
    throw;
  }
  progress(0.9, "evaluate");
  // (the maps are written once, by the evaluation, with their truth distances)
  WriteEstimates(out->dir(), e, out->streams(), /*write_maps=*/false);
  (*metrics)["slam.submaps"] = static_cast<double>(e.submaps.size());
  (*metrics)["slam.registrations_attempted"] = e.registrations_attempted;
  (*metrics)["slam.registrations_accepted"] = e.registrations_accepted;
  if (est->config.estimate_roll_bias && est->config.run_slam) {  // the graph's multibeam roll bias (docs/metrics.md)
    (*metrics)["slam.roll_bias_deg"] = e.slam_roll_bias_rad * 180.0 / M_PI;
    (*metrics)["slam.roll_bias_sigma_deg"] = e.slam_roll_bias_sigma_rad * 180.0 / M_PI;
    (*metrics)["slam.roll_bias_rounds"] = e.slam_roll_bias_rounds;
  }
  const EstimatorOutputs slam = AsWrittenSlam(std::move(e));
  EvaluateSlam(slam, truth, world.rays.get(), bathymetric, out->dir(), metrics, wall, threads);
  if (!slam.submap_estimates.empty()) out->streams()->push_back(kRegistrationErrorsCsv);
  for (const auto& [k, v] : dr_metrics) (*metrics)[k] = v;
  // the floor: the truth-posed map from the multibeam files as written (what `seatwin eval` reads)
  if (const auto mbes = LoadMultibeamTruth(out->dir().partial_dir()))
    EvaluateTruthPosed(slam.submap_pings, slam.slam_map.submap_id, *mbes, est->config.submap.min_range_m,
                       world.rays.get(), bathymetric, metrics, wall, threads);
}

// 5: the run-level metrics
void AddRunMetrics(const Flight& f, std::map<std::string, double>* metrics) {
  auto& m = *metrics;
  m["truth.samples"] = static_cast<double>(f.truth.size());
  m["truth.duration_s"] = f.truth.empty() ? 0.0 : sim::NsToSeconds(f.truth.back().t_ns);
  m["vehicle.cross_track_rms_m"] = f.cross_track_rms_m;
  m["vehicle.vertical_rms_m"] = f.vertical_rms_m;
  m["vehicle.mission_complete"] = f.mission_complete ? 1.0 : 0.0;
}

}  // namespace

RunResult Run(const Scenario& scenario_in, const RunOptions& options, sim::Diagnostics* diagnostics) {
  Scenario scenario = scenario_in;
  if (options.seed) scenario.random_seed = *options.seed;
  Preflight(scenario, options.preflight);  // everything refusable, before the run directory exists
  const Progress progress = [&](double f, const std::string& stage) {
    if (options.progress) options.progress(f, stage);
  };
  RunOutput out(scenario, options);  // 0 the run directory (refused before anything else), the resolved scenario
  if (scenario.manipulator) {        // a manipulator episode instead of the mission (scenarios/manip_run.h)
    RunResult result;
    progress(0.0, "manipulator");
    RunManipulatorScenario(scenario, out.dir(), out.streams(), &result.metrics);
    result.expectations = CheckExpectations(scenario.expect, result.metrics);
    result.run_dir = out.Commit(result.metrics, options, diagnostics);
    return result;
  }
  progress(0.0, "world");
  const World world = BuildWorldOf(scenario, diagnostics);  // 1 the world and its ray scene
  SensorSuite sensors(scenario.sensors, scenario.random_seed, world.rays.get(), options.threads);
  sensors.SetInitialPosition(scenario.mission.start.translation_m);  // the launch point, as a surface fix
  Estimators estimators = StartEstimators(scenario, world, sensors, options.threads);  // 4, fed online
  const Flight flight = Fly(scenario, world, &sensors, estimators.worker.get(), progress, diagnostics);  // 2, 3
  RunResult result;
  EstimateAndScore(scenario, world, flight, &sensors, &estimators, options.threads, progress, &out,
                   &result.metrics);       // 4, 5
  AddRunMetrics(flight, &result.metrics);  // 5
  result.expectations = CheckExpectations(scenario.expect, result.metrics);
  result.run_dir = out.Commit(result.metrics, options, diagnostics);  // 6 metrics, report, manifest, commit
  progress(1.0, "done");
  return result;
}

}  // namespace seatwin::scenarios
