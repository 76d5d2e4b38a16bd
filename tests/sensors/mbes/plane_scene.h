#pragma once
// An analytic render::RayScene of infinite planes, in double precision: the stand-in for the Embree scene
// in the multibeam tests (closed-form ranges, no meshing error).
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "render/ray_scene.h"

namespace seatwin::sensors::mbes::testing {

class PlaneScene : public render::RayScene {
 public:
  /// Plane n·p = offset (n unit), with an object and material id.
  struct Plane {
    Eigen::Vector3d n_W;
    double offset_m;
    int material_id = 0;
  };

  explicit PlaneScene(std::vector<Plane> planes, std::vector<scenes::Material> materials = {scenes::Material{}})
      : planes_(std::move(planes)) {
    scene_.materials = std::move(materials);
  }

  render::Hit Intersect(const render::Ray& ray) const override {
    render::Hit best;
    double t_best = ray.t_max_m;
    for (std::size_t i = 0; i < planes_.size(); ++i) {
      const Plane& p = planes_[i];
      const double den = p.n_W.dot(ray.dir_W);
      if (std::abs(den) < 1e-15) continue;
      const double t = (p.offset_m - p.n_W.dot(ray.origin_W)) / den;
      if (t < ray.t_min_m || t > t_best) continue;
      t_best = t;
      best.valid = true;
      best.distance_m = t;
      best.point_W = ray.origin_W + t * ray.dir_W;
      best.normal_W = den < 0.0 ? p.n_W : Eigen::Vector3d(-p.n_W);
      best.object_id = static_cast<int>(i);
      best.material_id = p.material_id;
      best.primitive_id = 0;
    }
    return best;
  }
  bool Occluded(const render::Ray& ray) const override { return Intersect(ray).valid; }
  void IntersectBatch(std::span<const render::Ray> rays, std::span<render::Hit> hits,
                      const render::BatchOptions& = {}) const override {
    for (std::size_t i = 0; i < rays.size(); ++i) hits[i] = Intersect(rays[i]);
  }
  render::ClosestPoint Closest(const Eigen::Vector3d&, double) const override { return {}; }
  const scenes::Scene& scene() const override { return scene_; }
  std::size_t triangle_count() const override { return 0; }

 private:
  std::vector<Plane> planes_;
  scenes::Scene scene_;
};

/// A flat seabed at depth z_m (W z down): plane z = z_m.
inline PlaneScene FlatSeabed(double z_m) { return PlaneScene({{Eigen::Vector3d::UnitZ(), z_m, 0}}); }

}  // namespace seatwin::sensors::mbes::testing
