#pragma once
/// @file
/// Ray-throughput measurement behind `seatwin-bench rays`: workloads (multibeam-like coherent fans and
/// random rays) over a scene, and the timing of our query API against raw Embree calls on the very same
/// rays in the same run (bench/embree_raw.h). Threads are std::threads, their count passed explicitly;
/// each thread traces a contiguous share of the rays.

#include <cstdint>
#include <span>
#include <vector>

#include "render/ray_scene.h"
#include "scenes/scene.h"

namespace seatwin::bench {

using render::BatchKernel;
using render::Ray;
using render::RayScene;

/// Multibeam-like fans: `pings` fans along a north-going track over the middle of the scene, each with
/// `beams` beams across track over ±65° and `subrays` rays per beam spread ±0.75° along track (the
/// multibeam engineer's 512 × 114 ≈ 58k rays per ping), from 10 m above the shallowest vertex, pointing down.
std::vector<Ray> MakeFanRays(const scenes::Scene& scene, int pings, int beams, int subrays);

/// `n` incoherent rays: origins uniform over the middle 90% of the scene's horizontal bounds, 0–10 m above
/// its shallowest vertex; directions uniform over the downward cone within 78° of nadir. Seeded, fixed.
std::vector<Ray> MakeRandomRays(const scenes::Scene& scene, std::size_t n, std::uint64_t seed);

/// The throughput of one (rays, threads) case. Throughputs are rays / (thread CPU seconds / threads):
/// the rate with `threads` cores to ourselves, robust to other processes sharing the machine (the wall-clock
/// rates are given too: the slowest thread's time in that path). Timing is paired ping by ping: in each
/// repetition every thread goes over its share in pings of 58 368 rays; each ping is traced once untimed
/// (warm-up), then by the six paths (raw batch, API batch kFloat and kExact, raw single, API single kFloat
/// and kExact) back to back, in an order rotated from ping to ping so that each path takes each place
/// equally often. Every figure is the median over the repetitions; ratios are medians of the
/// per-repetition ratios of summed thread CPU times, API over raw.
///
/// Like for like: raw Embree returns its float t and unnormalised Ng; the API's `HitPrecision::kFloat`
/// does the same work plus the Hit record (point, unit normal, material). `batch_ratio` / `single_ratio`
/// compare those. The default `kExact` path also refines every distance in double (ray_scene.h); its
/// cost is `batch_exact_ratio` / `single_exact_ratio`.
struct RayThroughput {
  std::size_t rays = 0;
  int threads = 1;
  double hit_fraction = 0.0;
  double api_batch_mrays_s = 0.0;         ///< IntersectBatch (kAuto kernel for `coherent`), HitPrecision::kFloat
  double api_batch_exact_mrays_s = 0.0;   ///< IntersectBatch, HitPrecision::kExact (the default)
  double raw_batch_mrays_s = 0.0;         ///< the raw Embree call IntersectBatch makes, same rays
  double api_single_mrays_s = 0.0;        ///< IntersectFloat per ray
  double api_single_exact_mrays_s = 0.0;  ///< Intersect per ray (kExact)
  double raw_single_mrays_s = 0.0;        ///< rtcIntersect1 per ray
  double api_batch_wall_mrays_s = 0.0;    ///< IntersectBatch kFloat, wall clock
  double raw_batch_wall_mrays_s = 0.0;    ///< raw batch, wall clock
  double batch_ratio = 0.0;               ///< API kFloat time / raw time, batches
  double single_ratio = 0.0;              ///< API kFloat time / raw time, single rays
  double batch_exact_ratio = 0.0;         ///< API kExact time / raw time, batches
  double single_exact_ratio = 0.0;        ///< API kExact time / raw time, single rays
};

/// Times API (kFloat and kExact) and raw tracing of `rays`, interleaved, `repeats` (≥ 1) repetitions,
/// medians reported.
RayThroughput MeasureRays(const RayScene& scene, std::span<const Ray> rays, bool coherent, int threads, int repeats);

/// Mrays/s (per CPU-second per thread) of IntersectBatch (kExact) with one explicit kernel, median of
/// `repeats`.
double MeasureKernel(const RayScene& scene, std::span<const Ray> rays, BatchKernel kernel, bool coherent, int threads,
                     int repeats);

}  // namespace seatwin::bench
