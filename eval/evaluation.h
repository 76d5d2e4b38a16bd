#pragma once
/// @file
/// Evaluation against ground truth (`seatwin eval`, and the end of `seatwin run`): trajectory errors, map
/// consistency (CBEE, #Cells, per-cell depth std) and map-to-truth distances. Definitions are documented
/// in docs/metrics.md; all of them are deterministic.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "sim/records.h"

namespace seatwin::eval {

/// Translation errors of an estimated trajectory against truth.
struct TrajectoryErrors {
  int samples = 0;          ///< estimate samples scored (those inside the truth's time span)
  double ate_rmse_m = 0.0;  ///< sqrt(mean |p_est − p_true|²), positions in W
  double ate_mean_m = 0.0;
  double ate_median_m = 0.0;
  double ate_max_m = 0.0;
  double rpe_rmse_m = 0.0;      ///< RMSE of the translation of (X_est(t)⁻¹X_est(t+Δ)) vs the same of truth
  double rpe_delta_s = 0.0;     ///< Δ used for RPE
  double final_error_m = 0.0;   ///< |p_est − p_true| at the last scored sample
  std::vector<double> error_m;  ///< per scored sample, in order
  std::vector<sim::TimeNs> t_ns;
};

/// Truth pose at t by interpolation (linear position, slerp rotation) of a time-sorted trajectory;
/// nullopt outside its span.
std::optional<sim::PoseVec> InterpolatePose(const std::vector<sim::TrajectorySample>& truth, sim::TimeNs t_ns);

/// ATE/RPE of `estimate` against `truth` (no alignment unless `align_se3`: then the estimate is first
/// aligned by the least-squares rigid transform of its positions onto the truth's, Umeyama without scale).
TrajectoryErrors EvaluateTrajectory(const std::vector<sim::TrajectorySample>& estimate,
                                    const std::vector<sim::TrajectorySample>& truth, double rpe_delta_s = 10.0,
                                    bool align_se3 = false);

/// A map as points in W tagged with the submap it came from (sim/records.h).
using sim::MapCloud;

/// Map consistency on a horizontal grid (2.5D) and a 3D grid.
struct ConsistencyMetrics {
  double cbee_rms_m = 0.0;       ///< CBEE (docs/metrics.md): RMS over cells of the consistency error
  int cbee_cells = 0;            ///< cells that contributed to CBEE (seen by ≥ 2 submaps)
  int cells_3d = 0;              ///< #Cells: occupied cells of the 3D grid
  double grid_std_mean_m = 0.0;  ///< mean over 2D cells hit by ≥ 2 submaps of the depth std
};

struct ConsistencyOptions {
  double cell_2d_m = 1.0;           ///< CBEE / std grid resolution
  double cell_3d_m = 0.5;           ///< #Cells grid resolution
  int points_per_submap_cell = 20;  ///< subsampling per submap and cell (auvlib: ~20)
  int draws = 10;                   ///< deterministic "draws" per cell (auvlib: 10 random ones)
  bool compute_cbee = true;         ///< false for 3D scenarios (pan-and-tilt), as in the thesis
};

ConsistencyMetrics EvaluateConsistency(const MapCloud& map, const ConsistencyOptions& options = {});

/// Distances of map points to the true surface.
struct MapToTruth {
  int points = 0;
  double mean_m = 0.0;
  double median_m = 0.0;
  double p95_m = 0.0;
};

/// `distance_fn(p_W)` returns the distance of a point to the true surface (e.g. a RayScene closest query).
MapToTruth EvaluateMapToTruth(const MapCloud& map, const std::function<double(const Eigen::Vector3d&)>& distance_fn);

}  // namespace seatwin::eval
