#pragma once
/// @file
/// Raw Embree baselines, for benchmarks only: the same rays traced with direct Embree calls and nothing
/// else (fill the Embree ray, call, read `tfar`), so that `seatwin bench rays` can state the cost of our
/// query API over raw Embree in the same run. Implemented in render/embree_ray_scene.cpp (the only file
/// that calls Embree); no Embree type appears here.

#include <span>

#include "render/ray_scene.h"

namespace seatwin::render {

/// Which raw Embree call traces the rays.
enum class RawKernel {
  kIntersect1Loop,  ///< rtcIntersect1 per ray
  kIntersect1M,     ///< rtcIntersect1M on streams of 256 rays, incoherent context
  kIntersect1MCoherent,  ///< rtcIntersect1M on streams of 256 rays, coherent context
  kIntersect16,          ///< rtcIntersect16 on packets of 16 consecutive rays (coherent context)
};

/// Traces `rays` against `scene` with the raw call `kernel` and writes each ray's Embree `tfar` (float
/// distance, +inf for no hit) to `tfar_out`.
/// @pre `scene` came from `RayScene::Build`; tfar_out.size() == rays.size(); unit directions.
void RawIntersect(const RayScene& scene, std::span<const Ray> rays, RawKernel kernel,
                  std::span<float> tfar_out);

/// The raw call that `IntersectBatch` makes for these options (the like-for-like baseline).
RawKernel RawKernelOf(const BatchOptions& options);

}  // namespace seatwin::render
