#include "scenarios/run_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <tuple>

#include "eval/floor.h"
#include "eval/metrics.h"
#include "scenarios/laser_dead_reckoning.h"
#include "scenarios/laser_offline.h"
#include "scenarios/scenario.h"
#include "scenes/world_config.h"
#include "sim/byte_sink.h"
#include "sim/csv.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
#include "sim/ply.h"

namespace seatwin::scenarios {

namespace fs = std::filesystem;

namespace {

// est/<name>_map.ply read back (empty when absent)
MapCloud MapFromPly(const fs::path& path) {
  MapCloud m;
  if (!fs::exists(path)) return m;
  const sim::PlyTable t = sim::PlyFromBinary(sim::ReadFile(path), path.string());
  const auto *x = t.Float("x"), *y = t.Float("y"), *z = t.Float("z");
  const auto* id = t.Int("submap");
  if (!x || !y || !z || !id)
    throw sim::InputError(sim::FileLocation{path.string()}, "PLY columns", "x, y, z, submap", "others");
  m.p_W.reserve(x->size()), m.submap_id.reserve(x->size());
  for (std::size_t i = 0; i < x->size(); ++i) {
    m.p_W.emplace_back((*x)[i], (*y)[i], (*z)[i]);
    m.submap_id.push_back((*id)[i]);
  }
  return m;
}

std::vector<sim::TrajectorySample> TumIfExists(const fs::path& p) {
  return fs::exists(p) ? sim::TrajectoryFromTum(sim::ReadFile(p), p.string()) : std::vector<sim::TrajectorySample>{};
}

// the columns of est/submaps.csv: index, id, centre time, DR and corrected pose, the corrected covariance's
// upper triangle (row-major); then (since the evaluation floor) the first and last ping_index and the DR
// covariance's upper triangle
std::string SubmapsHeader(bool with_floor) {
  std::ostringstream h;
  h << "index,id,t_center_s,x_dr_m,y_dr_m,z_dr_m,roll_dr_rad,pitch_dr_rad,yaw_dr_rad,"
       "x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",P" << r << c;
  if (!with_floor) return h.str();
  h << ",first_ping,last_ping";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",P_dr" << r << c;
  return h.str();
}

// a symmetric 6×6 from its upper triangle, read field by field
template <class Next>
sim::Matrix6d UpperTriangle(const Next& next) {
  sim::Matrix6d P;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b) P(a, b) = P(b, a) = next();
  return P;
}

// est/submaps.csv read back (the header of this version, or the one before it: then without the floor columns)
void ParseSubmaps(const std::string& text, const std::string& file, EstimatorOutputs* est) {
  const bool with_floor = text.compare(0, text.find('\n'), SubmapsHeader(false)) != 0;
  sim::CsvReader csv(text, SubmapsHeader(with_floor), file);
  while (csv.NextRow()) {
    SubmapEstimate e;
    csv.Num();  // index
    e.id = static_cast<std::uint64_t>(csv.Num());
    e.t_center_ns = csv.Time();
    for (int k = 0; k < 6; ++k) e.X_WI_dr[k] = csv.Num();
    for (int k = 0; k < 6; ++k) e.X_WI_slam[k] = csv.Num();
    e.P_slam = UpperTriangle([&] { return csv.Num(); });
    est->submap_estimates.push_back(e);
    if (!with_floor) continue;
    const auto first = static_cast<std::uint64_t>(csv.Num()), last = static_cast<std::uint64_t>(csv.Num());
    est->submap_pings.push_back({first, last});
    est->submap_P_dr.push_back(UpperTriangle([&] { return csv.Num(); }));
  }
}

// the columns of est/registrations.csv: the pair (new index, first reference index, how many consecutive
// submaps merged), outcome, acceptance, dof, NIS and gate (nan when not reached), overlap, iterations, q̂0 and q̂;
// then (since the evaluation floor) pICP's covariance (upper triangle) and the rows U of q used (6 × 6), then
// (since issue 22) the noise R of the test and update (upper triangle)
std::string RegistrationsHeader(bool with_covariance, bool with_noise) {
  std::ostringstream h;
  h << "new_index,ref_index,merged,outcome,accepted,dof,nis,gate,overlap,iterations,"
       "q0_x_m,q0_y_m,q0_z_m,q0_roll_rad,q0_pitch_rad,q0_yaw_rad,q_x_m,q_y_m,q_z_m,q_roll_rad,q_pitch_rad,q_yaw_rad";
  if (!with_covariance) return h.str();
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",P_q" << r << c;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) h << ",U" << r << c;
  if (!with_noise) return h.str();
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",R" << r << c;
  return h.str();
}

// an outcome from its name (slam::ToString), or the field refused
slam::RegistrationOutcome OutcomeFromName(sim::CsvReader* csv) {
  using O = slam::RegistrationOutcome;
  const std::string_view name = csv->Text();
  for (O o : {O::kAccepted, O::kTooFewPoints, O::kNotConverged, O::kDegenerateSkipped, O::kNoConstraint, O::kGated})
    if (name == slam::ToString(o)) return o;
  csv->Refuse("an outcome (accepted, too_few_points, not_converged, degenerate_skipped, no_constraint, gated)", name);
}

// an index column: a non-negative integer
std::size_t Index(sim::CsvReader* csv) {
  const long long v = csv->Int();
  if (v < 0) csv->Refuse("a non-negative index", std::to_string(v));
  return static_cast<std::size_t>(v);
}

// est/registrations.csv read back (any of the three headers); the merged patch is `merged` consecutive submaps from
// ref_index, as PoseSlam forms them
void ParseRegistrations(const std::string& text, const std::string& file, EstimatorOutputs* est) {
  const std::string_view first = std::string_view(text).substr(0, text.find('\n'));
  const bool with_covariance = first != RegistrationsHeader(false, false);
  const bool with_noise = with_covariance && first != RegistrationsHeader(true, false);
  sim::CsvReader csv(text, RegistrationsHeader(with_covariance, with_noise), file);
  const auto nan_ok = sim::CsvReader::NonFinite::kAllowed;
  while (csv.NextRow()) {
    slam::RegistrationRecord rec;
    rec.new_index = Index(&csv);
    const std::size_t ref = Index(&csv), merged = Index(&csv);
    for (std::size_t k = 0; k < std::max<std::size_t>(merged, 1); ++k) rec.ref_indices.push_back(ref + k);
    rec.outcome = OutcomeFromName(&csv);
    rec.accepted = csv.Flag();
    rec.dof = static_cast<int>(csv.Int());
    rec.nis = csv.Num(nan_ok), rec.gate = csv.Num(nan_ok), rec.overlap_fraction = csv.Num(nan_ok);
    rec.result.iterations = static_cast<int>(csv.Int());
    for (int k = 0; k < 6; ++k) rec.q0.mean[k] = csv.Num();
    for (int k = 0; k < 6; ++k) rec.result.q[k] = csv.Num();
    if (with_covariance) {
      rec.result.covariance = UpperTriangle([&] { return csv.Num(); });
      rec.U.resize(std::clamp(rec.dof, 0, 6), 6);
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) {
          const double u = csv.Num();
          if (a < rec.U.rows()) rec.U(a, b) = u;
        }
    }
    if (with_noise) rec.R = UpperTriangle([&] { return csv.Num(); });
    est->registrations.push_back(rec);
  }
}

// est/submaps.csv: corrected submap poses with covariance (upper triangle, row-major), then the floor columns
std::string SubmapsCsv(const EstimatorOutputs& est) {
  const bool with_floor = est.submap_pings.size() == est.submap_estimates.size() &&
                          est.submap_P_dr.size() == est.submap_estimates.size();
  sim::CsvWriter csv(SubmapsHeader(with_floor));
  for (std::size_t i = 0; i < est.submap_estimates.size(); ++i) {
    const auto& e = est.submap_estimates[i];
    csv.Int(static_cast<long long>(i)).Int(static_cast<long long>(e.id)).Time(e.t_center_ns);
    csv.Pose(e.X_WI_dr).Pose(e.X_WI_slam);
    const auto upper = [&](const sim::Matrix6d& P) {
      for (int r = 0; r < 6; ++r)
        for (int c = r; c < 6; ++c) csv.Num(P(r, c));
    };
    upper(e.P_slam);
    if (with_floor) {
      csv.Int(static_cast<long long>(est.submap_pings[i][0])).Int(static_cast<long long>(est.submap_pings[i][1]));
      upper(est.submap_P_dr[i]);
    }
    csv.EndRow();
  }
  return csv.str();
}

// est/registrations.csv: every registration attempt
std::string RegistrationsCsv(const EstimatorOutputs& est) {
  sim::CsvWriter csv(RegistrationsHeader(true, true));
  for (const auto& r : est.registrations) {
    csv.Int(static_cast<long long>(r.new_index))
        .Int(static_cast<long long>(r.ref_indices.empty() ? 0 : r.ref_indices.front()));
    csv.Int(static_cast<long long>(r.ref_indices.size())).Text(slam::ToString(r.outcome)).Int(r.accepted ? 1 : 0);
    csv.Int(r.dof).Num(r.nis).Num(r.gate).Num(r.overlap_fraction).Int(r.result.iterations);
    csv.Pose(r.q0.mean).Pose(r.result.q);
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) csv.Num(r.result.covariance(a, b));
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) csv.Num(a < r.U.rows() && r.U.cols() == 6 ? r.U(a, b) : 0.0);
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) csv.Num(r.R(a, b));
    csv.EndRow();
  }
  return csv.str();
}

// a trajectory through its TUM text (empty stays empty)
std::vector<sim::TrajectorySample> TumText(const std::vector<sim::TrajectorySample>& t, const std::string& name) {
  return t.empty() ? std::vector<sim::TrajectorySample>{} : sim::TrajectoryFromTum(sim::TrajectoryToTum(t), name);
}

// x at the PLY's float32 precision. Through a volatile: GCC 12.2 at -O3, when it vectorises two coordinates
// together, folds static_cast<double>(static_cast<float>(x)) to x, with a cast<float>().cast<double>() of
// Eigen or a scalar loop alike; that left the SLAM map's x and y unrounded in `seatwin run`, so two points'
// truth distances differed from `seatwin eval`'s (test Evaluation.AsWrittenSlamFromAMovedMapRoundsEveryPointAsThePly)
double Float32(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

// a map rounded in place to the PLY's float32
void RoundToFloat32(MapCloud* map) {
  for (auto& p : map->p_W) p = Eigen::Vector3d(Float32(p.x()), Float32(p.y()), Float32(p.z()));
}

// a map at the PLY's float32 precision
MapCloud AsFloat32(const MapCloud& from) {
  MapCloud to;
  to.p_W.reserve(from.p_W.size());
  for (const auto& p : from.p_W) to.p_W.emplace_back(Float32(p.x()), Float32(p.y()), Float32(p.z()));
  to.submap_id = from.submap_id;
  return to;
}

}  // namespace

EstimatorOutputs LoadEstimates(const fs::path& run_dir) {
  EstimatorOutputs est;
  est.dr = TumIfExists(run_dir / "est/dr.tum");
  est.slam = TumIfExists(run_dir / "est/slam.tum");
  est.usbl = TumIfExists(run_dir / "est/usbl.tum");
  est.dr_map = MapFromPly(run_dir / "est/dr_map.ply");
  est.slam_map = MapFromPly(run_dir / "est/slam_map.ply");
  LoadSubmapRecords(run_dir, &est);
  return est;
}

void LoadSubmapRecords(const fs::path& run_dir, EstimatorOutputs* est) {
  if (const fs::path p = run_dir / "est/submaps.csv"; fs::exists(p)) ParseSubmaps(sim::ReadFile(p), p.string(), est);
  if (const fs::path p = run_dir / "est/registrations.csv"; fs::exists(p))
    ParseRegistrations(sim::ReadFile(p), p.string(), est);
}

EstimatorOutputs AsWrittenDeadReckoning(const EstimatorOutputs& est) {
  EstimatorOutputs w;
  // trajectories through their TUM text, the map at the PLY's float32 precision
  w.dr = sim::TrajectoryFromTum(sim::TrajectoryToTum(est.dr), "est/dr.tum");
  w.usbl = TumText(est.usbl, "est/usbl.tum");
  w.dr_map = AsFloat32(est.dr_map);
  return w;
}

EstimatorOutputs AsWrittenSlam(const EstimatorOutputs& est) {
  EstimatorOutputs copy;
  copy.slam = est.slam;
  copy.submap_estimates = est.submap_estimates;
  copy.registrations = est.registrations;
  copy.submap_pings = est.submap_pings;
  copy.submap_P_dr = est.submap_P_dr;
  copy.slam_map = AsFloat32(est.slam_map);
  return AsWrittenSlam(std::move(copy));
}

EstimatorOutputs AsWrittenSlam(EstimatorOutputs&& est) {
  EstimatorOutputs w;
  w.slam = sim::TrajectoryFromTum(sim::TrajectoryToTum(est.slam), "est/slam.tum");
  // the map rounded in place (no second GB-sized copy)
  w.slam_map = std::move(est.slam_map);
  RoundToFloat32(&w.slam_map);
  // submap records through their CSV text
  if (!est.submap_estimates.empty()) {
    ParseSubmaps(SubmapsCsv(est), "est/submaps.csv", &w);
    ParseRegistrations(RegistrationsCsv(est), "est/registrations.csv", &w);
  }
  return w;
}

EstimatorOutputs AsWritten(const EstimatorOutputs& est) {
  EstimatorOutputs w = AsWrittenDeadReckoning(est);
  EstimatorOutputs s = AsWrittenSlam(est);
  w.slam = std::move(s.slam);
  w.slam_map = std::move(s.slam_map);
  w.submap_estimates = std::move(s.submap_estimates);
  w.registrations = std::move(s.registrations);
  w.submap_pings = std::move(s.submap_pings);
  w.submap_P_dr = std::move(s.submap_P_dr);
  return w;
}

void WriteEstimates(const sim::RunDirectory& run, const EstimatorOutputs& est, std::vector<std::string>* streams,
                    bool write_maps) {
  const auto put = [&](const std::string& rel, const std::string& content) {
    run.WriteText(rel, content);
    streams->push_back(rel);
  };
  put("est/dr.tum", sim::TrajectoryToTum(est.dr));
  put("est/slam.tum", sim::TrajectoryToTum(est.slam));
  if (!est.usbl.empty()) put("est/usbl.tum", sim::TrajectoryToTum(est.usbl));
  // corrected submap poses with covariance (upper triangle, row-major) and every registration attempt
  if (!est.submap_estimates.empty()) {
    put("est/submaps.csv", SubmapsCsv(est));
    put("est/registrations.csv", RegistrationsCsv(est));
  }
  // the maps (or only their names, when EvaluateEstimates writes them)
  for (const auto& [name, map] : {std::pair{"dr", &est.dr_map}, std::pair{"slam", &est.slam_map}}) {
    if (map->p_W.empty()) continue;
    const std::string rel = std::string("est/") + name + "_map.ply";
    if (write_maps) eval::WriteMapPly(run, rel, *map, nullptr, std::string(name) + " map");
    streams->push_back(rel);
  }
}

void EvaluateDeadReckoning(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                           const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                           std::map<std::string, double>* metrics, const std::optional<WallProbe>& wall, int threads) {
  eval::TrajectoryMetrics("dr", est.dr, truth, metrics);
  eval::TrajectoryMetrics("usbl", est.usbl, truth, metrics);
  eval::MapMetrics("dr", est.dr_map, scene, bathymetric, eval::Workers(threads), run, metrics);
  if (wall) eval::WallMetrics("dr", est.dr_map, *wall, metrics);
}

void EvaluateSlam(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                  const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                  std::map<std::string, double>* metrics, const std::optional<WallProbe>& wall, int threads) {
  eval::TrajectoryMetrics("slam", est.slam, truth, metrics);
  const auto errors = eval::SubmapMetrics(est.submap_estimates, est.submap_P_dr, est.registrations, truth, metrics);
  if (!est.submap_estimates.empty()) {
    fs::create_directories(run.Path(kRegistrationErrorsCsv).parent_path());
    run.WriteText(kRegistrationErrorsCsv, eval::RegistrationErrorsCsv(errors));
  }
  eval::MapMetrics("slam", est.slam_map, scene, bathymetric, eval::Workers(threads), run, metrics);
  if (wall) eval::WallMetrics("slam", est.slam_map, *wall, metrics);
}

void EvaluateEstimates(const EstimatorOutputs& est, const std::vector<sim::TrajectorySample>& truth,
                       const render::RayScene* scene, bool bathymetric, const sim::RunDirectory& run,
                       std::vector<std::string>* streams, std::map<std::string, double>* metrics,
                       const std::optional<WallProbe>& wall, int threads) {
  // the two sides, side by side when threads allow (each on half of them; the results do not depend on it),
  // each one's exception carried out of its block and rethrown here (the DR side's first)
  const int workers = eval::Workers(threads);
  const int half = std::max(1, workers / 2), rest = std::max(1, workers - half);
  std::map<std::string, double> dr_metrics, slam_metrics;
  std::exception_ptr error[2];
  sim::ParallelFor(workers >= 2 ? 2 : 1, 2, 1, [&](int, std::size_t side, std::size_t) {
    try {
      if (side == 0)
        EvaluateDeadReckoning(est, truth, scene, bathymetric, run, &dr_metrics, wall, workers >= 2 ? half : 1);
      else
        EvaluateSlam(est, truth, scene, bathymetric, run, &slam_metrics, wall, workers >= 2 ? rest : 1);
    } catch (...) {
      error[side] = std::current_exception();
    }
  });
  for (const auto& e : error)
    if (e) std::rethrow_exception(e);
  for (const auto* mm : {&dr_metrics, &slam_metrics})
    for (const auto& [k, v] : *mm) (*metrics)[k] = v;
  if (!est.submap_estimates.empty() &&
      std::find(streams->begin(), streams->end(), kRegistrationErrorsCsv) == streams->end())
    streams->push_back(kRegistrationErrorsCsv);
  // the maps listed in a fixed order
  for (const auto& [name, map] : {std::pair{"dr", &est.dr_map}, std::pair{"slam", &est.slam_map}}) {
    if (map->p_W.empty()) continue;
    const std::string rel = std::string("est/") + name + "_map.ply";
    if (std::find(streams->begin(), streams->end(), rel) == streams->end()) streams->push_back(rel);
  }
}

std::optional<MultibeamTruth> LoadMultibeamTruth(const fs::path& dir) {
  const fs::path pings = dir / "sensors/mbes/pings.bin", truths = dir / "truth/mbes_truth.bin";
  if (!fs::exists(pings) || !fs::exists(truths)) return std::nullopt;
  MultibeamTruth m;
  m.pings = sim::PingsFromBinary(sim::ReadFile(pings), pings.string());
  m.truths = sim::PingTruthsFromBinary(sim::ReadFile(truths), truths.string());
  return m;
}

void EvaluateTruthPosed(const std::vector<std::array<std::uint64_t, 2>>& submap_pings,
                        const std::vector<int>& map_submap_id, const MultibeamTruth& mbes, double min_range_m,
                        const render::RayScene* scene, bool bathymetric, std::map<std::string, double>* metrics,
                        const std::optional<WallProbe>& wall, int threads) {
  if (submap_pings.empty()) return;
  const std::optional<MapCloud> map = eval::TruthPosedMap(mbes.pings, mbes.truths, submap_pings, min_range_m);
  // the same soundings as the estimators' maps, or nothing (a run without its multibeam truth)
  if (!map || map->p_W.empty() || map->submap_id != map_submap_id) return;
  // at the PLY's float32 precision, as the estimators' maps are scored
  MapCloud rounded = *map;
  RoundToFloat32(&rounded);
  eval::MapScores("truth_posed", rounded, scene, bathymetric, eval::Workers(threads), metrics);
  if (wall) eval::WallMetrics("truth_posed", rounded, *wall, metrics);
  eval::ExcessRemovedMetrics("slam", metrics);
}

}  // namespace seatwin::scenarios

namespace seatwin::scenarios {

std::optional<WallProbe> HarbourWallProbe(const Scenario& scenario) {
  for (const auto& o : scenario.world.objects) {
    if (!o.harbour) continue;
    WallProbe w;
    w.X_WO = o.X_WO.ToPoseVec();
    w.x_min_m = 5.0;
    w.x_max_m = o.harbour->quay_length_m - 5.0;
    w.z_min_m = 1.0;
    w.z_max_m = o.harbour->depth_at_wall_m - 1.5;
    return w;
  }
  return std::nullopt;
}

EstimatorOutputs RunSlamOnDataset(const fs::path& dataset_dir, const fs::path& out_dir,
                                  const std::string& seatwin_version, bool overwrite) {
  // the output checked first (never the dataset, nor around it); removed again on an error
  sim::OutputPolicy output;
  output.overwrite = overwrite;
  output.inputs = {dataset_dir};
  sim::RunDirectory run(out_dir, output);
  // measurements and beliefs only
  const sim::Dataset data = sim::LoadDataset(dataset_dir);
  // the estimator settings travel with the dataset (its scenario.resolved.yaml; defaults without one)
  SlamSection section;
  bool pan_tilt = false;
  for (const auto& p : data.pings)
    if (p.sweep_index != data.pings.front().sweep_index) pan_tilt = true;
  if (fs::exists(dataset_dir / "scenario.resolved.yaml"))
    section = LoadScenarioFile(dataset_dir / "scenario.resolved.yaml").slam;
  const EstimatorConfig config = EstimatorConfigFrom(section, pan_tilt);
  EstimatorOutputs est = RunEstimators(data, config);
  sim::Manifest manifest;
  // the laser scanner's pixels triangulated again from the belief (est/laser_scanner/scans/, the run's bytes)
  TriangulateLaserDataset(dataset_dir, run, &manifest.streams,
                          static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  // a laser run without multibeam: the laser DR and SLAM as `seatwin run` ran them (scenarios/laser_dead_reckoning.h),
  // on the clouds just triangulated
  if (data.pings.empty() && fs::exists(dataset_dir / kLaserStripesFile)) {
    LaserDeadReckoning laser = RunLaserDeadReckoning(dataset_dir, LaserSlamConfigOfRun(dataset_dir),
                                                     run.Path(kLaserScansEstDir));
    est.dr = std::move(laser.dr);
    est.slam = std::move(laser.slam);
    est.dr_map = std::move(laser.dr_map);
    est.slam_map = std::move(laser.slam_map);
    est.registrations_attempted = static_cast<int>(laser.registrations.size());
    est.registrations_accepted = static_cast<int>(laser.slam_registrations_accepted);
  }
  manifest.seatwin_version = seatwin_version;
  manifest.scenario_name = "slam of " + dataset_dir.filename().string();
  WriteEstimates(run, est, &manifest.streams);
  manifest.complete = true;
  run.WriteText("manifest.json", sim::ManifestToJson(manifest));
  run.Commit();
  return est;
}

std::map<std::string, double> EvaluateRunDirectory(const fs::path& run_dir) {
  const sim::Manifest manifest = sim::ManifestFromJson(sim::ReadFile(run_dir / "manifest.json"),
                                                       (run_dir / "manifest.json").string());
  if (!manifest.complete)
    throw sim::InputError(sim::FileLocation{(run_dir / "manifest.json").string()}, "complete", "true", "false");
  const Scenario scenario = LoadScenarioFile(run_dir / "scenario.resolved.yaml");
  // the true surface, rebuilt from the resolved scenario
  const scenes::Scene scene = scenes::BuildWorld(scenario.world, scenario.random_seed, "", nullptr);
  std::unique_ptr<render::RayScene> ray_scene;
  if (!scene.objects.empty()) ray_scene = render::RayScene::Build(scene);
  const auto truth = sim::TrajectoryFromTum(sim::ReadFile(run_dir / "truth/trajectory.tum"), "truth/trajectory.tum");
  const EstimatorOutputs est = LoadEstimates(run_dir);
  // keep the counters the run recorded (they need the submaps, which are not files)
  std::map<std::string, double> metrics;
  if (fs::exists(run_dir / "metrics.json")) {
    const auto j = nlohmann::json::parse(sim::ReadFile(run_dir / "metrics.json"));
    for (const auto& [k, v] : j.items())
      if (v.is_number()) metrics[k] = v.get<double>();
  }
  // a laser run's maps are scored as `seatwin run` scores them: not bathymetric, #Cells on the laser grid
  const bool laser = fs::exists(run_dir / kLaserStripesFile);
  const bool bathymetric = !laser && !(scenario.sensors.mbes && scenario.sensors.mbes->model.pan_tilt.enabled);
  // rewrite in place: evaluation files go through a scratch run directory beside the run (never committed;
  // its destructor removes it), then are copied over
  sim::OutputPolicy scratch_policy;
  scratch_policy.inputs = {run_dir};
  fs::path scratch_dir = sim::NormalisedPath(run_dir);
  scratch_dir += ".eval";
  sim::RunDirectory scratch(scratch_dir, scratch_policy);
  std::vector<std::string> streams;
  const std::optional<WallProbe> wall = HarbourWallProbe(scenario);
  EvaluateEstimates(est, truth, ray_scene.get(), bathymetric, scratch, &streams, &metrics, wall);
  if (laser) {
    if (!est.dr_map.p_W.empty()) LaserCellMetrics("dr", est.dr_map, eval::Workers(0), &metrics);
    if (!est.slam_map.p_W.empty()) LaserCellMetrics("slam", est.slam_map, eval::Workers(0), &metrics);
  }
  if (const auto mbes = LoadMultibeamTruth(run_dir))
    EvaluateTruthPosed(est.submap_pings, est.slam_map.submap_id, *mbes,
                       EstimatorConfigFrom(scenario.slam, !bathymetric).submap.min_range_m, ray_scene.get(),
                       bathymetric, &metrics, wall, 0);
  // each file replaced whole (a copy beside it, renamed over it): a kill or a full disk mid-copy never leaves a
  // truncated file in the finished run
  for (const auto& f : streams) {
    fs::create_directories((run_dir / f).parent_path());
    fs::path tmp = run_dir / f;
    tmp += ".eval.tmp";
    fs::copy_file(scratch.Path(f), tmp, fs::copy_options::overwrite_existing);
    fs::rename(tmp, run_dir / f);
  }
  sim::WriteFile(run_dir / "metrics.json", MetricsToJson(metrics));
  scratch.Abandon();
  return metrics;
}

}  // namespace seatwin::scenarios
