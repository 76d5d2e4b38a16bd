#pragma once
/// @file
/// A `render::RayScene` view of a `render::PosedScene` (issue 21), so that the sensor models written against
/// RayScene (the laser scanner's image model, sensors/laser/laser_image.h) see the posed instances — the arm —
/// at their current poses. Intersect, IntersectFloat, Occluded and IntersectBatch answer as the posed scene
/// does (render/posed_scene.h: one traversal per part, ids numbered as in the equivalent single scene).
///
/// `scene()` is a scene holding the materials of the equivalent single scene (static first, then instance
/// by instance, as the posed scene numbers material ids) and one mesh-less object per object (names only):
/// what the image model reads (materials by id). `Closest` is not offered (nothing in the scanner loop needs
/// it): it answers "nothing within the radius". `triangle_count` sums the parts.
///
/// Thread-safety: as PosedScene's (queries concurrent; re-posing must not overlap a query).

#include <vector>

#include "render/posed_scene.h"
#include "render/ray_scene.h"
#include "scenes/scene.h"

namespace seatwin::manip {

class PosedRayScene final : public render::RayScene {
 public:
  /// @pre `posed` outlives this view; static_W and instances_I are the scenes `posed` was built from
  PosedRayScene(const render::PosedScene& posed, const scenes::Scene& static_W,
                const std::vector<scenes::Scene>& instances_I);

  render::Hit Intersect(const render::Ray& ray) const override { return posed_.Intersect(ray); }
  bool Occluded(const render::Ray& ray) const override { return posed_.Occluded(ray); }
  void IntersectBatch(std::span<const render::Ray> rays, std::span<render::Hit> hits,
                      const render::BatchOptions& options = {}) const override {
    posed_.IntersectBatch(rays, hits, options);
  }
  render::ClosestPoint Closest(const Eigen::Vector3d& /*p_W*/, double /*max_distance_m*/) const override { return {}; }
  const scenes::Scene& scene() const override { return index_; }
  std::size_t triangle_count() const override { return triangles_; }

 private:
  const render::PosedScene& posed_;
  scenes::Scene index_;  ///< materials and object names of the equivalent single scene (no meshes)
  std::size_t triangles_ = 0;
};

}  // namespace seatwin::manip
