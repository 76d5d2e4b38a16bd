#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "eval/consistency.h"
#include "eval/evaluation.h"
#include "eval/floor.h"
#include "eval/map_distance.h"
#include "sim/byte_sink.h"
#include "sim/dataset.h"
#include "sim/ply.h"

namespace seatwin::eval {

void WriteMapPly(const sim::RunDirectory& run, const std::string& rel, const MapCloud& map,
                 const std::vector<double>* truth_dist, const std::string& what) {
  sim::FileSink out(run.Path(rel));
  std::vector<std::string> floats = {"x", "y", "z"};
  if (truth_dist) floats.push_back("truth_dist_m");
  sim::PlyRowWriter ply(&out, floats, {"submap"}, map.p_W.size(), {"seatwin " + what + " in W (NED, m)"});
  const std::size_t nf = floats.size();
  for (std::size_t i = 0; i < map.p_W.size(); ++i) {
    const Eigen::Vector3d& p = map.p_W[i];
    const float f[4] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                        truth_dist ? static_cast<float>((*truth_dist)[i]) : 0.0f};
    ply.Row({f, nf}, {&map.submap_id[i], 1});
  }
  ply.Finish();
  out.Close();
}

int Workers(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
}

void TrajectoryMetrics(const std::string& name, const std::vector<sim::TrajectorySample>& t,
                       const std::vector<sim::TrajectorySample>& truth, Metrics* metrics) {
  if (t.empty()) return;
  auto& m = *metrics;
  const TrajectoryErrors e = EvaluateTrajectory(t, truth);
  m[name + ".ate_rmse_m"] = e.ate_rmse_m;
  m[name + ".ate_mean_m"] = e.ate_mean_m;
  m[name + ".ate_median_m"] = e.ate_median_m;
  m[name + ".ate_max_m"] = e.ate_max_m;
  m[name + ".rpe_rmse_m"] = e.rpe_rmse_m;
  m[name + ".final_error_m"] = e.final_error_m;
}

namespace {

// e = X ⊖ X_true of each submap with a true pose, its NEES eᵀP⁻¹e against P(i) (d = 6; non-finite skipped)
template <class PoseOf, class CovOf>
std::vector<std::array<double, 2>> PoseNees(const std::vector<sim::SubmapEstimate>& submaps,
                                            const std::vector<sim::TrajectorySample>& truth, const PoseOf& pose_of,
                                            const CovOf& cov_of) {
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i < submaps.size(); ++i) {
    const auto X_true = InterpolatePose(truth, submaps[i].t_center_ns);
    if (!X_true) continue;
    const sim::Vector6d err = sim::PoseDifference(pose_of(submaps[i]), *X_true);
    const double nees = err.dot(cov_of(i).ldlt().solve(err));
    if (std::isfinite(nees)) out.push_back({nees, 6.0});
  }
  return out;
}

// the errors of one registration that reached the χ² test (nullopt without both true frames)
std::optional<RegistrationError> ScoreRegistration(const slam::RegistrationRecord& r,
                                                   const std::vector<sim::SubmapEstimate>& submaps,
                                                   const std::vector<sim::TrajectorySample>& truth) {
  const std::size_t i = r.ref_indices.front(), j = r.new_index;
  if (i >= submaps.size() || j >= submaps.size()) return std::nullopt;
  const auto Xi = InterpolatePose(truth, submaps[i].t_center_ns);
  const auto Xj = InterpolatePose(truth, submaps[j].t_center_ns);
  if (!Xi || !Xj) return std::nullopt;
  const sim::PoseVec q_true = sim::TailToTail(*Xi, *Xj);
  const sim::Vector6d d = sim::PoseDifference(r.result.q, q_true), g = sim::PoseDifference(r.q0.mean, q_true);
  RegistrationError e;
  e.new_index = j, e.ref_index = i, e.accepted = r.accepted, e.dof = r.dof;
  e.error_m = d.head<3>().norm(), e.error_deg = d.tail<3>().norm() * 180.0 / M_PI;
  e.guess_error_m = g.head<3>().norm(), e.guess_error_deg = g.tail<3>().norm() * 180.0 / M_PI;
  const Eigen::VectorXd u = r.U * d;
  const Eigen::MatrixXd S = r.U * r.result.covariance * r.U.transpose();
  e.nees = u.dot(S.ldlt().solve(u));
  if (const auto n = RegistrationNoiseNees(r, q_true)) e.noise_nees = *n;
  return e;
}

// slam.picp_*: accepted updates' mean errors; over every tested one its NEES and the better-than-guess share
void RegistrationMetrics(const std::vector<RegistrationError>& errors, Metrics* metrics) {
  auto& m = *metrics;
  double err_t = 0, err_r = 0, guess_t = 0;
  int accepted = 0, better = 0;
  std::vector<std::array<double, 2>> nees, noise_nees;
  for (const auto& e : errors) {
    better += e.error_m < e.guess_error_m;
    if (std::isfinite(e.nees)) nees.push_back({e.nees, static_cast<double>(e.dof)});
    if (std::isfinite(e.noise_nees)) noise_nees.push_back({e.noise_nees, static_cast<double>(e.dof)});
    if (!e.accepted) continue;
    err_t += e.error_m, err_r += e.error_deg, guess_t += e.guess_error_m;
    ++accepted;
  }
  if (accepted > 0) {
    m["slam.picp_error_mean_m"] = err_t / accepted;
    m["slam.picp_error_mean_deg"] = err_r / accepted;
    m["slam.picp_guess_error_mean_m"] = guess_t / accepted;
  }
  if (errors.empty()) return;
  m["slam.picp_tested"] = static_cast<double>(errors.size());
  m["slam.picp_better_than_guess_fraction"] = static_cast<double>(better) / static_cast<double>(errors.size());
  NeesMetrics("slam", "picp_", SummariseNees(nees), metrics);
  if (!noise_nees.empty()) NeesMetrics("slam", "registration_", SummariseNees(noise_nees), metrics);
}

}  // namespace

std::vector<RegistrationError> SubmapMetrics(const std::vector<sim::SubmapEstimate>& submaps,
                                             const std::vector<sim::Matrix6d>& P_dr,
                                             const std::vector<slam::RegistrationRecord>& registrations,
                                             const std::vector<sim::TrajectorySample>& truth, Metrics* metrics) {
  if (submaps.empty()) return {};
  // NEES against the true pose of each frame I (body at the centre): the SLAM's, and DR's
  const NeesSummary slam = SummariseNees(PoseNees(
      submaps, truth, [](const sim::SubmapEstimate& e) { return e.X_WI_slam; },
      [&](std::size_t i) { return submaps[i].P_slam; }));
  NeesMetrics("slam", "", slam, metrics);
  if (slam.samples > 0) (*metrics)["slam.nees_inside_95_fraction"] = slam.below_upper_95;
  if (P_dr.size() == submaps.size())
    NeesMetrics("dr", "",
                SummariseNees(PoseNees(
                    submaps, truth, [](const sim::SubmapEstimate& e) { return e.X_WI_dr; },
                    [&](std::size_t i) { return P_dr[i]; })),
                metrics);
  // each registration that reached the χ² test against the true relative pose of its two submap frames
  std::vector<RegistrationError> errors;
  for (const auto& r : registrations) {
    if (r.dof < 1 || r.ref_indices.empty() || r.U.rows() != r.dof || r.U.cols() != 6) continue;
    if (auto e = ScoreRegistration(r, submaps, truth)) errors.push_back(*e);
  }
  RegistrationMetrics(errors, metrics);
  return errors;
}

std::string RegistrationErrorsCsv(const std::vector<RegistrationError>& errors) {
  std::ostringstream csv;
  csv << "new_index,ref_index,accepted,dof,error_m,error_deg,guess_error_m,guess_error_deg,nees,noise_nees\n";
  for (const auto& e : errors)
    csv << e.new_index << ',' << e.ref_index << ',' << (e.accepted ? 1 : 0) << ',' << e.dof << ','
        << sim::FormatDouble(e.error_m) << ',' << sim::FormatDouble(e.error_deg) << ','
        << sim::FormatDouble(e.guess_error_m) << ',' << sim::FormatDouble(e.guess_error_deg) << ','
        << sim::FormatDouble(e.nees) << ',' << sim::FormatDouble(e.noise_nees) << '\n';
  return csv.str();
}

std::vector<double> MapScores(const std::string& name, const MapCloud& map, const render::RayScene* scene,
                              bool bathymetric, int threads, Metrics* mm) {
  std::vector<double> dist;
  if (map.p_W.empty()) return dist;
  ConsistencyOptions options;
  options.compute_cbee = bathymetric;
  const ConsistencyMetrics c = EvaluateConsistencyFast(map, options, threads);
  if (bathymetric) {
    (*mm)[name + ".cbee"] = c.cbee_rms_m;
    (*mm)[name + ".cbee_cells"] = c.cbee_cells;
  }
  (*mm)[name + ".cells"] = c.cells_3d;
  (*mm)[name + ".grid_std_m"] = c.grid_std_mean_m;
  if (scene) {
    // closest points in parallel (each point its own slot: the same numbers for any thread count)
    dist = MapToTruthDistances(*scene, map.p_W, threads);
    const MapToTruth mt = EvaluateMapToTruth(
        map, [&, i = std::size_t{0}](const Eigen::Vector3d&) mutable { return dist[i++]; });
    (*mm)[name + ".map_to_truth_mean_m"] = mt.mean_m;
    (*mm)[name + ".map_to_truth_median_m"] = mt.median_m;
    (*mm)[name + ".map_to_truth_p95_m"] = mt.p95_m;
  }
  return dist;
}

void MapMetrics(const std::string& name, const MapCloud& map, const render::RayScene* scene, bool bathymetric,
                int threads, const sim::RunDirectory& run, Metrics* mm) {
  if (map.p_W.empty()) return;
  const std::vector<double> dist = MapScores(name, map, scene, bathymetric, threads, mm);
  WriteMapPly(run, "est/" + name + "_map.ply", map, scene ? &dist : nullptr, name + " map");
}

void WallMetrics(const std::string& name, const MapCloud& map, const WallProbe& wall, Metrics* metrics) {
  const Eigen::Isometry3d T_OW = sim::ToIsometry(wall.X_WO).inverse();
  std::vector<Eigen::Vector2d> xy;
  for (const auto& p_W : map.p_W) {
    const Eigen::Vector3d p = T_OW * p_W;
    if (p.x() >= wall.x_min_m && p.x() <= wall.x_max_m && p.z() >= wall.z_min_m && p.z() <= wall.z_max_m &&
        std::abs(p.y()) < wall.half_width_m)
      xy.emplace_back(p.x(), p.y());
  }
  if (xy.size() < 20) return;
  // the wall's own line in the map, y = a + b x (least squares): a map rotated or shifted as a whole
  // keeps a thin wall; only an inconsistent one (the wall seen twice) is thick
  Eigen::Matrix2d AtA = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Aty = Eigen::Vector2d::Zero();
  for (const auto& v : xy) {
    const Eigen::Vector2d a(1.0, v.x());
    AtA += a * a.transpose();
    Aty += a * v.y();
  }
  const Eigen::Vector2d line = AtA.ldlt().solve(Aty);
  std::vector<double> y;
  y.reserve(xy.size());
  for (const auto& v : xy) y.push_back((v.y() - line(0) - line(1) * v.x()) / std::hypot(1.0, line(1)));
  std::sort(y.begin(), y.end());
  const auto q = [&](double f) { return y[static_cast<std::size_t>(f * static_cast<double>(y.size() - 1))]; };
  (*metrics)[name + ".wall_thickness_m"] = q(0.95) - q(0.05);
  (*metrics)[name + ".wall_points"] = static_cast<double>(y.size());
}

std::string MetricsToJson(const Metrics& metrics) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : metrics) j[k] = v;
  return j.dump(2) + "\n";
}

}  // namespace seatwin::eval
