#pragma once
/// @file
/// Inside of render/ and the raw-Embree baselines of bench/ (bench/embree_raw.cpp), nobody else: the
/// Embree record fills the adapter uses (render/embree_ray_scene.cpp), shared so that the raw baselines
/// fill their records with the very same stores, and the committed Embree scene behind a RayScene.
/// Includes <embree3/rtcore.h>: only those two files may include this header.
///
/// Store forwarding (embree_ray_scene.cpp's file comment): ray records are written with the 16-byte
/// stores Embree's loads match; a 16-ray packet is loaded lane by lane.
#include <embree3/rtcore.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

#include "render/ray_scene.h"

namespace seatwin::render::internal {

constexpr unsigned kInvalidId = RTC_INVALID_GEOMETRY_ID;

/// The committed Embree scene of `scene`, or nullptr when `scene` did not come from RayScene::Build.
/// Valid while `scene` lives; tracing it is thread-safe, as the RayScene queries are.
RTCScene EmbreeSceneOf(const RayScene& scene);

inline float ToFloatT(double t) {
  if (std::isinf(t)) return t > 0 ? std::numeric_limits<float>::infinity() : 0.0f;
  return static_cast<float>(t);
}

// the ray record in three 16-byte stores, (org, tnear), (dir, time), (tfar, mask, id, flags): Embree loads
// these quads as vectors, and a vector load that spans several scalar stores cannot be forwarded from the
// store buffer (it waits until they reach the cache, i.e. until everything before them has retired, which
// exposed the previous ray's hit arithmetic: ×1.13 on a raw rtcIntersect1 loop over the harbour)
inline void FillRay(const Ray& r, RTCRay* out) {
#if defined(__SSE2__)
  float* f = &out->org_x;  // RTCRay is 16-byte aligned
  _mm_store_ps(f, _mm_setr_ps(static_cast<float>(r.origin_W.x()), static_cast<float>(r.origin_W.y()),
                              static_cast<float>(r.origin_W.z()), ToFloatT(r.t_min_m)));
  _mm_store_ps(f + 4, _mm_setr_ps(static_cast<float>(r.dir_W.x()), static_cast<float>(r.dir_W.y()),
                                  static_cast<float>(r.dir_W.z()), 0.0f));
  _mm_store_ps(f + 8, _mm_move_ss(_mm_castsi128_ps(_mm_setr_epi32(0, -1, 0, 0)), _mm_set_ss(ToFloatT(r.t_max_m))));
#else
  out->org_x = static_cast<float>(r.origin_W.x());
  out->org_y = static_cast<float>(r.origin_W.y());
  out->org_z = static_cast<float>(r.origin_W.z());
  out->tnear = ToFloatT(r.t_min_m);
  out->dir_x = static_cast<float>(r.dir_W.x());
  out->dir_y = static_cast<float>(r.dir_W.y());
  out->dir_z = static_cast<float>(r.dir_W.z());
  out->time = 0.0f;
  out->tfar = ToFloatT(r.t_max_m);
  out->mask = 0xFFFFFFFFu;
  out->id = 0;
  out->flags = 0;
#endif
}

// the ray and the hit ids (invalid), the ids as one 16-byte store of (v, primID, geomID, instID[0])
inline void FillRayHit(const Ray& r, RTCRayHit* out) {
  FillRay(r, &out->ray);
#if defined(__SSE2__)
  static_assert(offsetof(RTCHit, v) % 16 == 0 && offsetof(RTCHit, instID) == offsetof(RTCHit, v) + 12);
  _mm_store_si128(reinterpret_cast<__m128i*>(&out->hit.v), _mm_setr_epi32(0, -1, -1, -1));
#else
  out->hit.geomID = kInvalidId;
  out->hit.primID = kInvalidId;
  out->hit.instID[0] = kInvalidId;
#endif
}

// the fields of a 16-packet that Embree reads but never writes, and the instance ids it writes only with
// instancing (none here): set once per reused packet
inline void InitPacket16(RTCRayHit16* p) {
  for (int k = 0; k < 16; ++k) {
    p->ray.time[k] = 0.0f;
    p->ray.mask[k] = 0xFFFFFFFFu;
    p->ray.id[k] = 0;
    p->ray.flags[k] = 0;
    p->hit.instID[0][k] = kInvalidId;
  }
}

// the per-ray fields of up to 16 rays into a packet set up by InitPacket16, and the valid mask
inline void LoadLanes16(std::span<const Ray> rays, std::size_t begin, RTCRayHit16* p, int* valid) {
  const std::size_t n = std::min<std::size_t>(16, rays.size() - begin);
  for (std::size_t k = 0; k < 16; ++k) {
    // inactive lanes repeat the first ray (finite data)
    const Ray& r = rays[begin + (k < n ? k : 0)];
    p->ray.org_x[k] = static_cast<float>(r.origin_W.x());
    p->ray.org_y[k] = static_cast<float>(r.origin_W.y());
    p->ray.org_z[k] = static_cast<float>(r.origin_W.z());
    p->ray.tnear[k] = ToFloatT(r.t_min_m);
    p->ray.dir_x[k] = static_cast<float>(r.dir_W.x());
    p->ray.dir_y[k] = static_cast<float>(r.dir_W.y());
    p->ray.dir_z[k] = static_cast<float>(r.dir_W.z());
    p->ray.tfar[k] = ToFloatT(r.t_max_m);
    p->hit.geomID[k] = kInvalidId;
    valid[k] = k < n ? -1 : 0;
  }
}

// loads a fresh packet of up to 16 rays; returns the valid mask Embree expects (-1 valid, 0 invalid)
inline void LoadPacket16(std::span<const Ray> rays, std::size_t begin, RTCRayHit16* p, int* valid) {
  InitPacket16(p);
  LoadLanes16(rays, begin, p, valid);
}

// kAuto resolved: the fastest kernel measured on this Embree build (docs/scenes.md, `seatwin bench rays`)
inline BatchKernel ResolveKernel(const BatchOptions& options) {
  if (options.kernel != BatchKernel::kAuto) return options.kernel;
  return options.coherent ? BatchKernel::kPacket16 : BatchKernel::kSingle;
}

}  // namespace seatwin::render::internal
