#pragma once
// An analytic render::RayScene for the navigation-sensor tests: planar patches n·p = d restricted to an
// x interval (a cliff is two patches at different depths meeting at an edge).
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "render/ray_scene.h"

namespace seatwin::sensors::nav::testing {

struct PlanePatch {
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();  // unit normal
  double d = 0.0;                                  // n·p = d
  double x_lo = -std::numeric_limits<double>::infinity();
  double x_hi = std::numeric_limits<double>::infinity();
};

class AnalyticScene : public render::RayScene {
 public:
  explicit AnalyticScene(std::vector<PlanePatch> patches) : patches_(std::move(patches)) {}

  // a horizontal seabed at depth z_m
  static AnalyticScene Flat(double z_m) { return AnalyticScene({PlanePatch{Eigen::Vector3d::UnitZ(), z_m}}); }

  render::Hit Intersect(const render::Ray& ray) const override {
    render::Hit best;
    for (std::size_t i = 0; i < patches_.size(); ++i) {
      const PlanePatch& p = patches_[i];
      const double den = p.n_W.dot(ray.dir_W);
      if (std::abs(den) < 1e-15) continue;
      const double t = (p.d - p.n_W.dot(ray.origin_W)) / den;
      if (t < ray.t_min_m || t > ray.t_max_m) continue;
      const Eigen::Vector3d q = ray.origin_W + t * ray.dir_W;
      if (q.x() < p.x_lo || q.x() >= p.x_hi) continue;
      if (best.valid && t >= best.distance_m) continue;
      best.valid = true;
      best.distance_m = t;
      best.point_W = q;
      best.normal_W = den < 0 ? p.n_W : Eigen::Vector3d(-p.n_W);
      best.object_id = static_cast<int>(i);
      best.material_id = 0;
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
  std::vector<PlanePatch> patches_;
  scenes::Scene scene_;
};

}  // namespace seatwin::sensors::nav::testing
