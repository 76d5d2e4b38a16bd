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
/// valid, else kMapToTruthFar_m. The same numbers for any `threads` (each point its own slot).
///
/// Faster search: a point first searches within r = d_q + |p − q| of the previous point q of its chunk
/// (distance d_q), when r < kMapToTruthNear_m. The true surface distance is 1-Lipschitz, so r contains the
/// closest point; and whatever r, a valid answer is the closest point of the scene: `Closest` culls no
/// candidate within its radius (render/ray_scene.h), so a candidate at distance ≤ r means the closest one
/// is found too. An invalid answer falls back to the two searches above, so the distance is the same.
/// @pre threads ≥ 1 (less is taken as 1).
std::vector<double> MapToTruthDistances(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                        int threads);

/// The same distances with the two fixed radii only (the pre-neighbour search, for tests and benchmarks).
std::vector<double> MapToTruthDistancesTwoRadii(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                                int threads);

}  // namespace seatwin::scenarios
