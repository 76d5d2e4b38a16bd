#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "eval/consistency.h"
#include "eval/evaluation.h"
#include "eval/map_distance.h"
#include "sim/byte_sink.h"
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

void SubmapMetrics(const std::vector<sim::SubmapEstimate>& submaps,
                   const std::vector<slam::RegistrationRecord>& registrations,
                   const std::vector<sim::TrajectorySample>& truth, Metrics* metrics) {
  if (submaps.empty()) return;
  auto& m = *metrics;
  // NEES against the true pose of each frame I (body at the centre)
  double nees_sum = 0;
  int n = 0, inside = 0;
  constexpr double kChi2_6_95 = 12.5916;
  for (const auto& e : submaps) {
    const auto X_true = InterpolatePose(truth, e.t_center_ns);
    if (!X_true) continue;
    const sim::Vector6d err = sim::PoseDifference(e.X_WI_slam, *X_true);
    const double nees = err.dot(e.P_slam.ldlt().solve(err));
    if (!std::isfinite(nees)) continue;
    nees_sum += nees;
    inside += nees < kChi2_6_95;
    ++n;
  }
  if (n > 0) {
    m["slam.nees_mean"] = nees_sum / n;
    m["slam.nees_inside_95_fraction"] = static_cast<double>(inside) / n;
  }
  // each accepted pICP update against the true relative pose of its two submap frames
  double err_t = 0, err_r = 0, guess_t = 0;
  int accepted = 0;
  for (const auto& r : registrations) {
    if (!r.accepted || r.ref_indices.empty()) continue;
    const std::size_t i = r.ref_indices.front(), j = r.new_index;
    if (i >= submaps.size() || j >= submaps.size()) continue;
    const auto Xi = InterpolatePose(truth, submaps[i].t_center_ns);
    const auto Xj = InterpolatePose(truth, submaps[j].t_center_ns);
    if (!Xi || !Xj) continue;
    const sim::PoseVec q_true = sim::TailToTail(*Xi, *Xj);
    const sim::PoseVec d = sim::PoseDifference(r.result.q, q_true);
    err_t += d.head<3>().norm();
    err_r += d.tail<3>().norm();
    guess_t += sim::PoseDifference(r.q0.mean, q_true).head<3>().norm();
    ++accepted;
  }
  if (accepted > 0) {
    m["slam.picp_error_mean_m"] = err_t / accepted;
    m["slam.picp_error_mean_deg"] = err_r / accepted * 180.0 / M_PI;
    m["slam.picp_guess_error_mean_m"] = guess_t / accepted;
  }
}

void MapMetrics(const std::string& name, const MapCloud& map, const render::RayScene* scene, bool bathymetric,
                int threads, const sim::RunDirectory& run, Metrics* mm) {
  if (map.p_W.empty()) return;
  ConsistencyOptions options;
  options.compute_cbee = bathymetric;
  const ConsistencyMetrics c = EvaluateConsistencyFast(map, options, threads);
  if (bathymetric) {
    (*mm)[name + ".cbee"] = c.cbee_rms_m;
    (*mm)[name + ".cbee_cells"] = c.cbee_cells;
  }
  (*mm)[name + ".cells"] = c.cells_3d;
  (*mm)[name + ".grid_std_m"] = c.grid_std_mean_m;
  std::vector<double> dist;
  if (scene) {
    // closest points in parallel (each point its own slot: the same numbers for any thread count)
    dist = MapToTruthDistances(*scene, map.p_W, threads);
    const MapToTruth mt = EvaluateMapToTruth(
        map, [&, i = std::size_t{0}](const Eigen::Vector3d&) mutable { return dist[i++]; });
    (*mm)[name + ".map_to_truth_mean_m"] = mt.mean_m;
    (*mm)[name + ".map_to_truth_median_m"] = mt.median_m;
    (*mm)[name + ".map_to_truth_p95_m"] = mt.p95_m;
  }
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
