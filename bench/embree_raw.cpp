// The raw-Embree baselines (embree_raw.h): the rays of a benchmark traced by direct Embree calls on the
// committed scene of a RayScene, the records filled with the adapter's own stores (render/embree_internal.h).
// With render/embree_ray_scene.cpp the only file that calls rtc* functions.
#include "bench/embree_raw.h"

#include <embree3/rtcore.h>

#include <limits>
#include <vector>

#include "render/embree_internal.h"
#include "sim/assert.h"

namespace seatwin::bench {

using render::internal::kInvalidId;

struct RawHits::Impl {
  RawKernel kernel = RawKernel::kIntersect1Loop;
  std::vector<RTCRayHit> records;    // kIntersect1Loop, kIntersect1M*
  std::vector<RTCRayHit16> packets;  // kIntersect16 (64-byte aligned by the allocator)
};

RawHits::RawHits() : impl(std::make_unique<Impl>()) {}
RawHits::~RawHits() = default;

float RawHits::distance(std::size_t i) const {
  if (impl->kernel == RawKernel::kIntersect16) {
    const RTCRayHit16& p = impl->packets[i / 16];
    return p.hit.geomID[i % 16] == kInvalidId ? std::numeric_limits<float>::infinity() : p.ray.tfar[i % 16];
  }
  const RTCRayHit& r = impl->records[i];
  return r.hit.geomID == kInvalidId ? std::numeric_limits<float>::infinity() : r.ray.tfar;
}

namespace {

void Raw(RTCScene rtc, std::span<const Ray> rays, RawKernel kernel, RawHits::Impl* out) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  out->kernel = kernel;
  const std::size_t n = rays.size();
  switch (kernel) {
    case RawKernel::kIntersect1Loop:
      out->records.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        render::internal::FillRayHit(rays[i], &out->records[i]);
        rtcIntersect1(rtc, &context, &out->records[i]);
      }
      break;
    case RawKernel::kIntersect1M:
    case RawKernel::kIntersect1MCoherent:
      context.flags = kernel == RawKernel::kIntersect1MCoherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                                : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
      out->records.resize(n);
      for (std::size_t i = 0; i < n; ++i) render::internal::FillRayHit(rays[i], &out->records[i]);
      rtcIntersect1M(rtc, &context, out->records.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
      break;
    case RawKernel::kIntersect16: {
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      // each packet filled, then traced (filling the next one first, as IntersectBatch does, was measured
      // slower here: the record array is not in L1 as the API's three stack packets are)
      out->packets.resize((n + 15) / 16);
      alignas(64) int valid[16];
      for (std::size_t p = 0; p < out->packets.size(); ++p) {
        render::internal::LoadPacket16(rays, 16 * p, &out->packets[p], valid);
        rtcIntersect16(valid, rtc, &context, &out->packets[p]);
      }
      break;
    }
  }
}

}  // namespace

void RawIntersect(const RayScene& scene, std::span<const Ray> rays, RawKernel kernel, RawHits* out) {
  const RTCScene rtc = render::internal::EmbreeSceneOf(scene);
  SEATWIN_DEMAND(rtc != nullptr && out != nullptr);
  Raw(rtc, rays, kernel, out->impl.get());
}

void RawIntersect(const RayScene& scene, std::span<const Ray> rays, RawKernel kernel, std::span<float> tfar_out) {
  SEATWIN_DEMAND(tfar_out.size() == rays.size());
  RawHits out;
  RawIntersect(scene, rays, kernel, &out);
  for (std::size_t i = 0; i < rays.size(); ++i) tfar_out[i] = out.distance(i);
}

RawKernel RawKernelOf(const BatchOptions& options) {
  switch (render::internal::ResolveKernel(options)) {
    case render::BatchKernel::kStream:
      return options.coherent ? RawKernel::kIntersect1MCoherent : RawKernel::kIntersect1M;
    case render::BatchKernel::kPacket16: return RawKernel::kIntersect16;
    default: return RawKernel::kIntersect1Loop;
  }
}

}  // namespace seatwin::bench
