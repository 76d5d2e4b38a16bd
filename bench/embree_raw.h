#pragma once
/// @file
/// Raw Embree baselines, for benchmarks only: the same rays traced with direct Embree calls the way a
/// direct Embree user would (an array of Embree ray/hit records for the whole batch, filled from the rays,
/// traced in place, results left in the records), so that `seatwin-bench rays` can state the cost of our
/// query API over raw Embree in the same run. The records are filled with the API's own 16-byte stores
/// (render/embree_internal.h), so the raw side is not slowed by what the API avoids. Implemented in
/// bench/embree_raw.cpp, the one file outside render/ that calls Embree (the bench-only target
/// seatwin_bench_embree_raw); no Embree type appears here.

#include <cstddef>
#include <memory>
#include <span>

#include "render/ray_scene.h"

namespace seatwin::bench {

using render::BatchOptions;
using render::Ray;
using render::RayScene;

/// Which raw Embree call traces the rays.
enum class RawKernel {
  kIntersect1Loop,       ///< rtcIntersect1 per ray (an RTCRayHit array)
  kIntersect1M,          ///< one rtcIntersect1M over the RTCRayHit array, incoherent context
  kIntersect1MCoherent,  ///< one rtcIntersect1M over the RTCRayHit array, coherent context
  kIntersect16,          ///< rtcIntersect16 per packet of 16 consecutive rays (an RTCRayHit16 array)
};

/// The Embree hit records of the last raw call (kept between calls so their memory is reused, as the
/// caller's Hit array is reused by the API side of a benchmark).
class RawHits {
 public:
  RawHits();
  ~RawHits();
  RawHits(const RawHits&) = delete;
  RawHits& operator=(const RawHits&) = delete;

  /// Embree's float distance of ray i of the last call, +inf for no hit.
  float distance(std::size_t i) const;

  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// Traces `rays` against `scene` with the raw call `kernel`, results in `out`.
/// @pre `scene` came from `RayScene::Build`; unit directions.
void RawIntersect(const RayScene& scene, std::span<const Ray> rays, RawKernel kernel, RawHits* out);

/// As above, copying the distances to `tfar_out` (+inf for no hit). @pre tfar_out.size() == rays.size()
void RawIntersect(const RayScene& scene, std::span<const Ray> rays, RawKernel kernel, std::span<float> tfar_out);

/// The raw call that `IntersectBatch` makes for these options (the like-for-like baseline).
RawKernel RawKernelOf(const BatchOptions& options);

}  // namespace seatwin::bench
