#include "scenarios/laser_dead_reckoning.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "eval/consistency.h"
#include "eval/evaluation.h"
#include "eval/metrics.h"
#include "optics/stripe_cloud.h"
#include "scenarios/laser_offline.h"
#include "scenarios/run_eval.h"
#include "scenarios/scenario.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/ply.h"
#include "sim/pose.h"
#include "sim/sensor_streams.h"
#include "slam/dr_ekf.h"
#include "slam/laser_slam.h"

namespace seatwin::scenarios {

namespace fs = std::filesystem;

namespace {

// a navigation stream of the run, or nothing when the run has none
template <class F>
auto ReadIfPresent(const fs::path& run_dir, const std::string& rel, const F& parse) {
  const fs::path p = run_dir / rel;
  return fs::exists(p) ? parse(sim::ReadFile(p), p.string()) : decltype(parse(std::string(), std::string())){};
}

// the DR filter as the estimators configure it (scenarios/online_estimator.cpp: from the launch point)
// and its honest attitude: the AHRS bias and heading random walk it cannot average in P_X_WB, not in P_o
// (slam/dr_ekf.h)
slam::DeadReckoningEkf MakeFilter(const sim::NominalCalibration& calib) {
  slam::DrConfig c = slam::DrConfigFromCalibration(calib, {}, /*honest_attitude=*/true);
  c.initial_xy_m = calib.initial_position_W_m.head<2>();
  c.initial_sigma_xy_m = calib.initial_position_sigma_m;
  if (const std::string problem = c.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{"calib/nominal.json"}, "dead-reckoning configuration: " + problem);
  return slam::DeadReckoningEkf(c);
}

// DR poses at the laser images: navigation records and image stamps in merge order (t, kind, index)
// and, from a second filter fed the same records, its output at every image (OnPing: the Eq (3)–(4)
// displacement since the previous image) for the SLAM's submaps, index-aligned with the poses
std::vector<sim::TrajectorySample> PosesAtImages(const sim::NominalCalibration& calib, const sim::Dataset& nav,
                                                 const std::vector<sim::LaserStripes>& images,
                                                 std::vector<slam::PingDisplacement>* D) {
  using Key = std::tuple<sim::TimeNs, int, std::size_t>;
  std::vector<Key> order;
  for (std::size_t i = 0; i < nav.ahrs.size(); ++i) order.emplace_back(nav.ahrs[i].t_ns, 0, i);
  for (std::size_t i = 0; i < nav.depth.size(); ++i) order.emplace_back(nav.depth[i].t_ns, 1, i);
  for (std::size_t i = 0; i < nav.dvl.size(); ++i) order.emplace_back(nav.dvl[i].t_ns, 2, i);
  for (std::size_t i = 0; i < images.size(); ++i) order.emplace_back(images[i].t_ns, 6, i);
  std::sort(order.begin(), order.end());
  slam::DeadReckoningEkf dr = MakeFilter(calib), ds = MakeFilter(calib);
  std::vector<sim::TrajectorySample> out;
  for (const auto& [t, kind, i] : order) {
    if (kind == 0) dr.Update(nav.ahrs[i]), ds.Update(nav.ahrs[i]);  // (auto-initialises)
    if (!dr.initialized()) continue;
    if (kind == 1) dr.Update(nav.depth[i]), ds.Update(nav.depth[i]);
    if (kind == 2) dr.Update(nav.dvl[i]), ds.Update(nav.dvl[i]);
    if (kind == 6) {
      D->push_back(ds.OnPing(t, images[i].image_index));
      slam::DeadReckoningEkf at = dr;  // a copy predicted to the image: the filter sees navigation only
      at.PredictTo(t);
      sim::TrajectorySample s;
      s.t_ns = t;
      s.X_WB = at.pose();
      out.push_back(s);
    }
  }
  return out;
}

// one scan cloud as written: its points in C with the laser model's covariance, each with the position of its
// image in the DR output (rows whose image precedes the filter's initialisation left out)
struct ScanPoints {
  int scan = 0;
  std::vector<Eigen::Vector3d> p_C;
  std::vector<Eigen::Matrix3d> P_C;
  std::vector<std::size_t> at;
};

// the scan clouds in scan order (a folder's listing order is the file system's: sorted, so the map's bytes are not)
std::vector<std::pair<int, fs::path>> ScanCloudFiles(const fs::path& scans_dir) {
  std::vector<std::pair<int, fs::path>> clouds;
  if (!fs::is_directory(scans_dir)) return clouds;
  for (const auto& e : fs::directory_iterator(scans_dir)) {
    const std::string stem = e.path().stem().string();  // scan_NNNNNN
    if (e.path().extension() == ".ply" && stem.rfind("scan_", 0) == 0 && stem.size() > 5 &&
        stem.find_first_not_of("0123456789", 5) == std::string::npos)
      clouds.emplace_back(std::stoi(stem.substr(5)), e.path());
  }
  std::sort(clouds.begin(), clouds.end());
  return clouds;
}

// (points with |p_C| outside [min_range_m, max_range_m] left out: the light curtain's false peaks, slam::RangeGated)
ScanPoints ReadScan(int scan, const fs::path& path, const std::unordered_map<std::int64_t, std::size_t>& at_image,
                    double min_range_m, double max_range_m) {
  const sim::PlyTable t = sim::PlyFromBinary(sim::ReadFile(path), path.string());
  const char* names[] = {"x", "y", "z", "cov_xx", "cov_xy", "cov_xz", "cov_yy", "cov_yz", "cov_zz"};
  std::vector<const std::vector<float>*> c;
  for (const char* n : names) c.push_back(t.Float(n));
  const auto* image = t.Int("image");
  if (std::count(c.begin(), c.end(), nullptr) > 0 || !image)
    throw sim::InputError(sim::FileLocation{path.string()}, "columns x y z cov_xx..cov_zz image", "the scan cloud's",
                          "others");
  ScanPoints out;
  out.scan = scan;
  for (std::size_t n = 0; n < t.rows(); ++n) {
    const auto k = at_image.find((*image)[n]);
    if (k == at_image.end()) continue;  // before the filter's initialisation
    const auto v = [&](int col) { return static_cast<double>((*c[static_cast<std::size_t>(col)])[n]); };
    Eigen::Matrix3d P;
    P << v(3), v(4), v(5), v(4), v(6), v(7), v(5), v(7), v(8);
    const Eigen::Vector3d p(v(0), v(1), v(2));
    if (p.norm() < min_range_m || p.norm() > max_range_m) continue;
    out.p_C.push_back(p);
    out.P_C.push_back(P);
    out.at.push_back(k->second);
  }
  return out;
}

// the scans placed with a pose per image: p_W = (X_WB(t_k) ⊕ X_BS) · p_C, submap_id = scan index
sim::MapCloud PlaceScans(const std::vector<ScanPoints>& scans, const std::vector<sim::PoseVec>& X_WB,
                         const sim::PoseVec& X_BS) {
  sim::MapCloud map;
  for (const ScanPoints& s : scans)
    for (std::size_t n = 0; n < s.p_C.size(); ++n) {
      map.p_W.push_back(sim::ToIsometry(sim::Compound(X_WB[s.at[n]], X_BS)) * s.p_C[n]);
      map.submap_id.push_back(s.scan);
    }
  return map;
}

constexpr std::size_t kMinSubmapPoints = 1000;  // a scan with fewer (e.g. cut by the filter's start) joins the next

// the laser SLAM (slam/laser_slam.h) with each scan a submap, its steps the scan's images, D[k] the DR output
// at image k; returns the submap of each image (the last one for images after it), empty without a submap, and
// in `centre` each submap's central image (its frame I: FormLaserSubmap's mp)
std::vector<std::size_t> RunSlam(const std::vector<ScanPoints>& scans, const std::vector<slam::PingDisplacement>& D,
                                 const std::vector<std::uint32_t>& scan_of, const sim::PoseVec& X_BS,
                                 slam::LaserSlam* slam, std::vector<std::size_t>* centre) {
  std::unordered_map<int, const ScanPoints*> by_scan;
  for (const ScanPoints& s : scans) by_scan[s.scan] = &s;
  std::vector<std::size_t> submap_of(D.size(), 0);
  std::size_t k0 = 0;  // the first image of the pending submap
  slam::LaserScan pending;
  pending.X_BS = X_BS;
  for (std::size_t k = 0; k < D.size(); ++k) {
    pending.step_t_ns.push_back(D[k].t_ns);
    if (k + 1 < D.size() && scan_of[k + 1] == scan_of[k]) continue;
    if (const auto s = by_scan.find(static_cast<int>(scan_of[k])); s != by_scan.end())
      for (std::size_t n = 0; n < s->second->p_C.size(); ++n) {
        pending.points_S.Add(s->second->p_C[n], s->second->P_C[n]);
        pending.point_step.push_back(static_cast<std::uint32_t>(s->second->at[n] - k0));
      }
    if (pending.points_S.size() < kMinSubmapPoints) continue;
    pending.id = slam->size();
    const std::vector<slam::PingDisplacement> Dk(D.begin() + static_cast<std::ptrdiff_t>(k0),
                                                 D.begin() + static_cast<std::ptrdiff_t>(k + 1));
    slam->AddHold({pending}, {Dk});
    centre->push_back(k0 + Dk.size() / 2);
    std::fill(submap_of.begin() + static_cast<std::ptrdiff_t>(k0), submap_of.end(), slam->size() - 1);
    pending = slam::LaserScan{};
    pending.X_BS = X_BS;
    k0 = k + 1;
  }
  return slam->size() == 0 ? std::vector<std::size_t>{} : submap_of;
}

// a laser registration as PoseSlam's record (what eval::SubmapMetrics scores)
slam::RegistrationRecord AsPoseSlamRecord(const slam::LaserRegistrationRecord& r) {
  slam::RegistrationRecord p;
  p.new_index = r.new_index;
  p.ref_indices = {r.ref_index};
  p.overlap_fraction = r.overlap_fraction;
  p.q0 = r.q0;
  p.result = r.result;
  p.outcome = r.outcome;
  p.accepted = r.accepted;
  p.dof = r.dof;
  p.U = r.U;
  p.nis = r.nis;
  p.R = r.R;
  p.reason = r.reason;
  return p;
}

}  // namespace

slam::LaserSlamConfig LaserSlamConfigFrom(const SlamSection& s) {
  slam::LaserSlamConfig c = slam::LaserSlamConfig::Recommended();
  c.max_candidates = 1;
  c.slam.picp.max_iterations = 30;
  c.settle_window = 5;
  // the scans' points as 3 cm means, the navigation's relative attitude kept, outliers down-weighted
  // (docs/laser_slam.md "Means, translation, Geman–McClure")
  c.voxel_m = 0.03;
  c.slam.picp.estimate_rotation = false;
  c.slam.picp.robust_scale_m = 0.01;
  c.slam.overlap_fraction = s.overlap_fraction;
  c.slam.gate_probability = s.gate_probability;
  c.slam.drift_sigma_fraction = s.drift_sigma_fraction;
  if (s.augmentation_noise_scale) c.slam.augmentation_noise_scale = *s.augmentation_noise_scale;
  if (s.registration_covariance_scale) c.slam.registration_covariance_scale = *s.registration_covariance_scale;
  if (s.update_roll_pitch) c.slam.update_roll_pitch = *s.update_roll_pitch;
  c.slam.degenerate_policy = s.degenerate_policy == "skip" ? slam::DegeneratePolicy::kSkip
                                                           : slam::DegeneratePolicy::kSubspace;
  if (s.picp.degeneracy_ratio) c.slam.picp.degeneracy_ratio = *s.picp.degeneracy_ratio;
  if (s.picp.max_iterations) c.slam.picp.max_iterations = *s.picp.max_iterations;
  if (s.picp.point_to_point_min_sigma_m) c.slam.picp.point_to_point_min_sigma_m = *s.picp.point_to_point_min_sigma_m;
  if (s.picp.robust_scale_m) c.slam.picp.robust_scale_m = *s.picp.robust_scale_m;
  if (s.picp.estimate_rotation) c.slam.picp.estimate_rotation = *s.picp.estimate_rotation;
  if (s.picp.residual_variance_factor) c.slam.picp.residual_variance_factor = *s.picp.residual_variance_factor;
  c.use_coarse = c.slam.picp.estimate_rotation;  // translation only: the coarse stage's rotation would replace the
                                                 // navigation's
  c.blend_corrections = s.blend_corrections;
  return c;
}

double DvlHorizontalBiasSigma(const sensors::nav::DvlConfig& dvl) {
  return dvl.beam_bias_sigma_mps / (std::sqrt(2.0) * std::sin(dvl.beam_angle_deg * M_PI / 180.0));
}

namespace {

// a noise figure of calib/nominal.json (noise.<sensor>.<key>), nothing without it
std::optional<double> NoiseBelief(const sim::NominalCalibration& calib, const fs::path& nominal, const char* sensor,
                                  const char* key) {
  const auto s = calib.noise.find(sensor);
  if (s == calib.noise.end()) return std::nullopt;
  const auto v = s->second.find(key);
  if (v == s->second.end()) return std::nullopt;
  if (!(v->second >= 0.0))
    throw sim::InputError(sim::FileLocation{nominal.string()}, std::string("noise.") + sensor + "." + key,
                          "a number >= 0", std::to_string(v->second));
  return v->second;
}

std::optional<sim::NominalCalibration> CalibrationOfRun(const fs::path& nominal) {
  if (!fs::exists(nominal)) return std::nullopt;
  return sim::NominalCalibrationFromJson(sim::ReadFile(nominal), nominal.string());
}

}  // namespace

double VelocityBiasBelief(const fs::path& run_dir) {
  const fs::path nominal = run_dir / "calib/nominal.json";
  const auto calib = CalibrationOfRun(nominal);
  return calib ? NoiseBelief(*calib, nominal, "dvl", "velocity_bias_mps").value_or(0.0) : 0.0;
}

void ApplyNavigationBelief(const fs::path& run_dir, bool chain_heading, slam::LaserSlamConfig* c) {
  const fs::path nominal = run_dir / "calib/nominal.json";
  const auto calib = CalibrationOfRun(nominal);
  if (!calib) return;
  c->velocity_bias_sigma_mps = NoiseBelief(*calib, nominal, "dvl", "velocity_bias_mps").value_or(0.0);
  c->slam.attitude_bias_sigma_rad = slam::DrConfigFromCalibration(*calib, {}, true).attitude_bias_sigma_rad;
  c->slam.heading_random_walk_rad_per_sqrt_s =
      chain_heading ? NoiseBelief(*calib, nominal, "ahrs", "heading_random_walk_rad_per_sqrt_s").value_or(0.0) : 0.0;
}

std::optional<slam::LaserSlamConfig> LaserSlamConfigOfRun(const fs::path& run_dir) {
  const fs::path resolved = run_dir / "scenario.resolved.yaml";
  const std::optional<Scenario> scenario = fs::exists(resolved) ? std::optional(LoadScenarioFile(resolved))
                                                                : std::nullopt;
  const SlamSection section = scenario ? scenario->slam : SlamSection{};
  if (!section.enabled) return std::nullopt;
  slam::LaserSlamConfig c = LaserSlamConfigFrom(section);
  ApplyNavigationBelief(run_dir, section.chain_heading, &c);
  if (const std::string problem = c.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{resolved.string()}, "laser SLAM configuration (slam:): " + problem);
  return c;
}

LaserDeadReckoning RunLaserDeadReckoning(const fs::path& run_dir) {
  return RunLaserDeadReckoning(run_dir, LaserSlamConfigOfRun(run_dir));
}

LaserDeadReckoning RunLaserDeadReckoning(const fs::path& run_dir, const std::optional<slam::LaserSlamConfig>& config,
                                         const fs::path& scans_dir) {
  LaserDeadReckoning out;
  if (!fs::exists(run_dir / kLaserStripesFile)) return out;
  const fs::path nominal = run_dir / "calib/nominal.json";
  const sim::NominalCalibration calib = sim::NominalCalibrationFromJson(sim::ReadFile(nominal), nominal.string());
  sim::Dataset nav;
  nav.ahrs = ReadIfPresent(run_dir, "sensors/ahrs/ahrs.csv", sim::AhrsFromCsv);
  nav.depth = ReadIfPresent(run_dir, "sensors/depth/depth.csv", sim::DepthFromCsv);
  nav.dvl = ReadIfPresent(run_dir, "sensors/dvl/dvl.csv", sim::DvlFromCsv);
  const fs::path stripes = run_dir / kLaserStripesFile;
  const std::vector<sim::LaserStripes> images = sim::LaserStripesFromBinary(sim::ReadFile(stripes), stripes.string());
  std::vector<slam::PingDisplacement> D;
  out.dr = PosesAtImages(calib, nav, images, &D);
  const sim::PoseVec X_BS = calib.X_BS.count("laser_scanner") ? calib.X_BS.at("laser_scanner") : sim::PoseVec::Zero();
  std::unordered_map<sim::TimeNs, const sim::LaserStripes*> image_at;
  for (const sim::LaserStripes& s : images) image_at[s.t_ns] = &s;
  std::unordered_map<std::int64_t, std::size_t> at_image;  // image_index -> position in out.dr
  std::vector<std::uint32_t> scan_of;
  std::vector<sim::PoseVec> X_WB_dr, X_WB_slam;
  for (std::size_t k = 0; k < out.dr.size(); ++k) {
    const sim::LaserStripes* s = image_at.at(out.dr[k].t_ns);
    at_image[static_cast<std::int64_t>(s->image_index)] = k;
    scan_of.push_back(s->scan_index);
    X_WB_dr.push_back(out.dr[k].X_WB);
  }
  // the maps' points: the SLAM's range gate (its default without a SLAM), so DR and SLAM place the same points
  const slam::LaserSlamConfig gate = config ? *config : slam::LaserSlamConfig::Recommended();
  std::vector<ScanPoints> scans;
  for (const auto& [scan, path] : ScanCloudFiles(scans_dir.empty() ? run_dir / kLaserScansDir : scans_dir))
    scans.push_back(ReadScan(scan, path, at_image, gate.min_range_m, gate.max_range_m));
  out.dr_map = PlaceScans(scans, X_WB_dr, X_BS);
  if (!config) return out;
  // the SLAM. The map: each image's DR pose moved with its submap's correction, X_WI' ⊕ (⊖X_WI ⊕ X_WB,k), so a scan is
  // placed as the rigid cloud its registrations aligned. The trajectory: with blend_corrections, blended between the
  // two submaps whose centres bracket the image (slam::CorrectedPoseAt), so it does not step between holds.
  slam::LaserSlam slam(*config);
  std::vector<std::size_t> centre;
  const std::vector<std::size_t> submap_of = RunSlam(scans, D, scan_of, X_BS, &slam, &centre);
  if (submap_of.empty()) return out;
  slam::SubmapCorrections corrections;
  for (std::size_t i = 0; i < slam.size(); ++i) {
    corrections.t_centre_ns.push_back(D[centre[i]].t_ns);
    corrections.X_WI_dr.push_back(slam.pose_slam().dr_pose(i));
    corrections.X_WI.push_back(slam.pose_slam().pose(i));
  }
  for (std::size_t k = 0; k < D.size(); ++k) {
    X_WB_slam.push_back(slam.pose_slam().CorrectedPose(submap_of[k], D[k].X_WB));
    out.slam.push_back(sim::TrajectorySample{});
    out.slam.back().t_ns = D[k].t_ns;
    out.slam.back().X_WB = slam::CorrectedPoseAt(corrections, submap_of[k], D[k].t_ns, D[k].X_WB,
                                                 config->blend_corrections);
  }
  out.slam_map = PlaceScans(scans, X_WB_slam, X_BS);
  out.slam_submaps = slam.size();
  for (const slam::LaserRegistrationRecord& r : slam.registrations()) out.slam_registrations_accepted += r.accepted;
  for (std::size_t i = 0; i < slam.size(); ++i) {
    const slam::PoseSlam& ps = slam.pose_slam();
    out.submap_estimates.push_back({ps.submap_id(i), D[centre[i]].t_ns, ps.dr_pose(i), ps.pose(i), ps.covariance(i)});
    out.submap_P_dr.push_back(D[centre[i]].P_X_WB);
  }
  out.registrations = slam.registrations();
  out.slam_config = slam.config();
  return out;
}

std::string LaserRegistrationsCsv(const LaserDeadReckoning& dr, const std::vector<sim::TrajectorySample>& truth) {
  std::ostringstream csv;
  csv << "ref_index,new_index,overlap,coarse_success,coarse_used,coarse_error_m,coarse_error_deg,rerun,termination,"
         "iterations,point_to_point_iterations,associations,degenerate_directions,outcome,accepted,dof,nis,"
         "guess_error_m,guess_error_deg,error_m,error_deg,picp_nees6\n";
  for (const slam::LaserRegistrationRecord& r : dr.registrations) {
    const auto Xi = eval::InterpolatePose(truth, dr.submap_estimates[r.ref_index].t_center_ns);
    const auto Xn = eval::InterpolatePose(truth, dr.submap_estimates[r.new_index].t_center_ns);
    const sim::PoseVec q_true = Xi && Xn ? sim::TailToTail(*Xi, *Xn) : sim::PoseVec::Constant(NAN);
    const sim::Vector6d e = sim::PoseDifference(r.result.q, q_true), g = sim::PoseDifference(r.q0.mean, q_true);
    const sim::Vector6d c = sim::PoseDifference(r.coarse.q, q_true);
    const double nees6 = e.dot(r.result.covariance.ldlt().solve(e));
    const auto f = [](double x) { return sim::FormatDouble(x); };
    const double deg = 180.0 / M_PI;
    csv << r.ref_index << ',' << r.new_index << ',' << f(r.overlap_fraction) << ',' << r.coarse.success << ','
        << r.coarse_used << ',' << f(c.head<3>().norm()) << ',' << f(c.tail<3>().norm() * deg) << ','
        << r.rerun_from_navigation << ',' << slam::ToString(r.result.termination) << ',' << r.result.iterations << ','
        << r.result.point_to_point_iterations << ','
        << (r.result.associations.empty() ? 0 : r.result.associations.back()) << ',' << r.result.degenerate_directions
        << ',' << static_cast<int>(r.outcome) << ',' << r.accepted << ',' << r.dof << ',' << f(r.nis) << ','
        << f(g.head<3>().norm()) << ',' << f(g.tail<3>().norm() * deg) << ',' << f(e.head<3>().norm()) << ','
        << f(e.tail<3>().norm() * deg) << ',' << f(nees6) << '\n';
  }
  return csv.str();
}

int LaserMapCells(const sim::MapCloud& map, double cell_m, int threads) {
  eval::ConsistencyOptions options;
  options.compute_cbee = false;
  options.cell_3d_m = cell_m;
  return map.p_W.empty() ? 0 : eval::EvaluateConsistencyFast(map, options, threads).cells_3d;
}

void LaserCellMetrics(const std::string& name, const sim::MapCloud& map, int threads,
                      std::map<std::string, double>* metrics) {
  (*metrics)[name + ".cells_0.5m"] = metrics->at(name + ".cells");
  (*metrics)[name + ".cells"] = LaserMapCells(map, kLaserCellM, threads);
}

void EvaluateLaserDeadReckoning(const sim::RunDirectory& run, const std::vector<sim::TrajectorySample>& truth,
                                const render::RayScene* scene, int threads, std::vector<std::string>* streams,
                                std::map<std::string, double>* metrics) {
  const LaserDeadReckoning dr = RunLaserDeadReckoning(run.partial_dir());
  if (dr.dr.empty()) return;
  run.WriteText("est/dr.tum", sim::TrajectoryToTum(dr.dr));
  streams->push_back("est/dr.tum");
  eval::TrajectoryMetrics("dr", dr.dr, truth, metrics);
  eval::MapMetrics("dr", dr.dr_map, scene, /*bathymetric=*/false, eval::Workers(threads), run, metrics);
  LaserCellMetrics("dr", dr.dr_map, eval::Workers(threads), metrics);
  streams->push_back("est/dr_map.ply");
  if (dr.slam.empty()) return;
  run.WriteText("est/slam.tum", sim::TrajectoryToTum(dr.slam));
  streams->push_back("est/slam.tum");
  eval::TrajectoryMetrics("slam", dr.slam, truth, metrics);
  eval::MapMetrics("slam", dr.slam_map, scene, /*bathymetric=*/false, eval::Workers(threads), run, metrics);
  LaserCellMetrics("slam", dr.slam_map, eval::Workers(threads), metrics);
  streams->push_back("est/slam_map.ply");
  // the registrations against truth: slam.picp_error_*, slam.picp_nees_*, slam.registration_nees_*, slam.nees_*
  std::vector<slam::RegistrationRecord> records;
  for (const slam::LaserRegistrationRecord& r : dr.registrations) records.push_back(AsPoseSlamRecord(r));
  const auto errors = eval::SubmapMetrics(dr.submap_estimates, dr.submap_P_dr, records, truth, metrics);
  fs::create_directories(run.Path(kRegistrationErrorsCsv).parent_path());
  run.WriteText(kRegistrationErrorsCsv, eval::RegistrationErrorsCsv(errors));
  run.WriteText(kLaserRegistrationsCsv, LaserRegistrationsCsv(dr, truth));
  streams->push_back(kRegistrationErrorsCsv);
  streams->push_back(kLaserRegistrationsCsv);
  (*metrics)["slam.submaps"] = static_cast<double>(dr.slam_submaps);
  (*metrics)["slam.registrations_accepted"] = static_cast<double>(dr.slam_registrations_accepted);
}

}  // namespace seatwin::scenarios
