#pragma once
/// @file
/// Map-to-truth distances at full-survey size: the distance of every map point to the true surface, as
/// `EvaluateEstimates` scores it (docs/metrics.md "Map to truth"), on several threads.

#include <Eigen/Core>
#include <vector>

#include "render/ray_scene.h"

namespace seatwin::scenarios {

/// The first search radius of the closest-point query, m (most map points lie within it).
inline constexpr double kMapToTruthNear_m = 0.5;
/// The full search radius, m; also the distance given to a point with no surface within it.
inline constexpr double kMapToTruthFar_m = 50.0;

/// Per point of p_W (W, m), its distance to the closest surface point of `scene`, m: the distance of
/// `scene.Closest(p, kMapToTruthNear_m)` when valid, else of `scene.Closest(p, kMapToTruthFar_m)` when
/// valid, else kMapToTruthFar_m (the closest point within the near radius is the closest point: the
/// query's culling is conservative). Contiguous chunks on `threads` threads, each point its own slot:
/// the same numbers for any thread count.
///
/// Measured on the 24.4 M-point pockmarks maps (bench/eval_maps): a first radius taken from the previous
/// point (its distance plus the step, or its closest triangle) gives the same distances but costs 3–8 %
/// more CPU: the time is spent in the candidate-triangle callback of `Closest`, not in the search radius.
/// @pre threads ≥ 1 (less is taken as 1).
std::vector<double> MapToTruthDistances(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                        int threads);

}  // namespace seatwin::scenarios
