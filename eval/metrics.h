#pragma once
/// @file
/// The metrics of a run (docs/metrics.md), one function per family, each adding `name.*` keys to a metrics
/// map: trajectory errors (ATE, RPE), the SLAM's consistency against truth (submap NEES, pICP errors), a
/// map's consistency and distance to the true surface, and a wall's apparent thickness. They score what
/// the estimators wrote (est/, read back or `AsWritten`), never anything they did not, so `seatwin eval` on
/// a run gives the run's numbers. All deterministic, and independent of `threads`.

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "render/ray_scene.h"
#include "sim/records.h"
#include "sim/run_directory.h"
#include "slam/pose_slam.h"

namespace seatwin::eval {

/// The metrics of a run: sorted keys (metrics.json).
using Metrics = std::map<std::string, double>;

/// `threads` as given, or (0) the hardware's, at most 8.
int Workers(int threads);

/// ATE/RPE of one trajectory against truth as `name.ate_rmse_m`, … (nothing for an empty trajectory).
void TrajectoryMetrics(const std::string& name, const std::vector<sim::TrajectorySample>& trajectory,
                       const std::vector<sim::TrajectorySample>& truth, Metrics* metrics);

/// One scored pICP registration (accepted or gated: its result reached the χ² test), against the true
/// relative pose q_true = ⊖X_true(I_ref) ⊕ X_true(I_new) of its two submap frames.
struct RegistrationError {
  std::size_t new_index = 0, ref_index = 0;
  bool accepted = false;
  int dof = 0;                                        ///< d: the rows of U
  double error_m = 0.0, error_deg = 0.0;              ///< |q̂ ⊖ q_true|: translation, rotation
  double guess_error_m = 0.0, guess_error_deg = 0.0;  ///< the same of the initial guess q0
  double nees = 0.0;  ///< (U e)ᵀ (U P_q̂ Uᵀ)⁻¹ (U e), e = q̂ ⊖ q_true, P_q̂ pICP's own covariance
  /// the same with R, the noise the SLAM's test and update used (eval/consistency.h); NaN without R
  double noise_nees = std::numeric_limits<double>::quiet_NaN();
};

/// The SLAM's consistency against truth, docs/metrics.md "Filter honesty": the NEES of each corrected
/// submap pose against the true pose of its frame I (`slam.nees_*`, d = 6), the same of the DR pose with
/// its DR covariance `P_dr` (index-aligned with `submaps`; `dr.nees_*`, skipped when empty), each accepted
/// pICP update's errors (`slam.picp_error_mean_m`, `_deg`, `slam.picp_guess_error_mean_m`), and over every
/// registration that reached the χ² test its NEES (`slam.picp_nees_*`, d = dof; `slam.registration_nees_*` with
/// the noise R the SLAM used) and
/// `slam.picp_better_than_guess_fraction`. Returns the per-registration errors of the latter.
std::vector<RegistrationError> SubmapMetrics(const std::vector<sim::SubmapEstimate>& submaps,
                                             const std::vector<sim::Matrix6d>& P_dr,
                                             const std::vector<slam::RegistrationRecord>& registrations,
                                             const std::vector<sim::TrajectorySample>& truth, Metrics* metrics);

/// The per-registration errors as CSV (eval/registration_errors.csv; columns as the struct's fields).
std::string RegistrationErrorsCsv(const std::vector<RegistrationError>& errors);

/// One map: consistency (`name.cells`, `name.grid_std_m`, and with `bathymetric` `name.cbee`), the distance
/// of each point to the true surface of `scene` when given (`name.map_to_truth_*`), on `threads` threads.
/// Returns the distances (empty without a scene).
std::vector<double> MapScores(const std::string& name, const sim::MapCloud& map, const render::RayScene* scene,
                              bool bathymetric, int threads, Metrics* metrics);

/// `MapScores`, then est/<name>_map.ply written with those distances.
void MapMetrics(const std::string& name, const sim::MapCloud& map, const render::RayScene* scene, bool bathymetric,
                int threads, const sim::RunDirectory& run, Metrics* metrics);

/// A map as est/*_map.ply, streamed to its file: x y z in W, submap id and, when given, the distance to the
/// true surface (`truth_dist_m`).
void WriteMapPly(const sim::RunDirectory& run, const std::string& rel, const sim::MapCloud& map,
                 const std::vector<double>* truth_dist, const std::string& what);

/// A vertical wall to measure in the maps (the harbour's main quay wall): in the frame O of the harbour
/// object the wall face is the plane y = 0; map points with x ∈ [x_min, x_max], z ∈ [z_min, z_max] and
/// |y| < half_width_m are the wall's; its apparent thickness is P95(y) − P5(y) of those points about the
/// wall's own fitted line (a wall seen twice by a drifting map is thick).
struct WallProbe {
  sim::PoseVec X_WO = sim::PoseVec::Zero();
  double x_min_m = 0, x_max_m = 0, z_min_m = 0, z_max_m = 0, half_width_m = 4.0;
};

/// `name.wall_thickness_m` and `name.wall_points` (nothing with fewer than 20 wall points).
void WallMetrics(const std::string& name, const sim::MapCloud& map, const WallProbe& wall, Metrics* metrics);

/// The metrics as the JSON of metrics.json (sorted keys, shortest round-trip numbers; NaN, "not
/// applicable", as null).
std::string MetricsToJson(const Metrics& metrics);

}  // namespace seatwin::eval
