#pragma once
/// @file
/// Map-to-truth distances at full-survey size: the distance of every map point to the true surface, as
/// `EvaluateEstimates` scores it (docs/metrics.md "Map to truth"), on several threads.

#include <Eigen/Core>
#include <vector>

#include "render/ray_scene.h"

namespace seatwin::eval {

/// The first search radius of the closest-point query, m (most map points lie within it).
inline constexpr double kMapToTruthNear_m = 0.5;
/// The full search radius, m; also the distance given to a point with no surface within it.
inline constexpr double kMapToTruthFar_m = 50.0;

/// Per point of p_W (W, m), its distance to the closest surface point of `scene`, m: what
/// `scene.Closest(p, kMapToTruthNear_m)`, else `scene.Closest(p, kMapToTruthFar_m)`, else kMapToTruthFar_m
/// gives (the loop EvaluateEstimates ran before). Contiguous chunks on `threads` threads, each point its
/// own slot: the same numbers for any thread count.
///
/// How: `Closest` returns the smallest over all triangles of d_t = |ClosestPointOnTriangle(p, a, b, c) − p|
/// (vertices cast from float; its culling is conservative, render/ray_scene.h), or nothing beyond its
/// radius; so the value is d* = min_t d_t when d* ≤ kMapToTruthFar_m, else kMapToTruthFar_m. Here every
/// triangle is bucketed on a horizontal grid by its xy box (widened by 1e-6 (1 + |coordinate|)), and d* is
/// found exactly: the previous point's closest triangle first, then rings of cells around p, skipping a
/// cell or a box farther than the best so far (plus a slack of 1e-6 (1 + |p|∞) for rounding), until the
/// unsearched part of the plane is farther than the best (or than kMapToTruthFar_m). d_t is computed by the
/// same inline function on the same floats as `Closest`'s callback, so the minima are the same doubles.
/// Points off the grid's numeric range (non-finite, beyond 1e12 cells) ask `scene` itself.
///
/// Measured on the 24.4 M-point pockmarks maps (bench/eval_maps): 1.4× less CPU than the scene queries;
/// a first scene radius taken from the previous point gives the same distances but costs 3–8 % more CPU.
/// @pre threads ≥ 1 (less is taken as 1).
std::vector<double> MapToTruthDistances(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                        int threads);

}  // namespace seatwin::eval
