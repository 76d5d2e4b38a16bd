#pragma once
// An exact, analytic `render::RayScene` for the laser tests: infinite planes and spheres in W.
#include <cmath>
#include <limits>
#include <vector>

#include "render/ray_scene.h"

namespace seatwin::sensors::laser::testing {

class AnalyticScene : public render::RayScene {
 public:
  struct PlaneObj {
    Eigen::Vector3d n;  // unit
    double d;           // n·p = d
    int material;
  };
  struct SphereObj {
    Eigen::Vector3d c;
    double r;
    int material;
  };

  AnalyticScene() { scene_.materials = {scenes::Material{}}; }
  int AddPlane(const Eigen::Vector3d& n, double d, int material = 0) {
    planes_.push_back({n.normalized(), d, material});
    return Count() - 1;
  }
  int AddSphere(const Eigen::Vector3d& c, double r, int material = 0) {
    spheres_.push_back({c, r, material});
    return Count() - 1;
  }
  scenes::Scene& mutable_scene() { return scene_; }

  render::Hit Intersect(const render::Ray& ray) const override {
    render::Hit best;
    double tb = ray.t_max_m;
    int id = 0;
    for (const auto& p : planes_) {
      const double den = p.n.dot(ray.dir_W);
      if (std::abs(den) > 1e-15) {
        const double t = (p.d - p.n.dot(ray.origin_W)) / den;
        if (t >= ray.t_min_m && t <= tb) {
          tb = t;
          best = Make(ray, t, den < 0 ? p.n : Eigen::Vector3d(-p.n), id, p.material);
        }
      }
      ++id;
    }
    for (const auto& s : spheres_) {
      const Eigen::Vector3d oc = ray.origin_W - s.c;
      const double b = oc.dot(ray.dir_W), cc = oc.squaredNorm() - s.r * s.r;
      const double disc = b * b - cc;
      if (disc >= 0.0) {
        for (double t : {-b - std::sqrt(disc), -b + std::sqrt(disc)}) {
          if (t >= ray.t_min_m && t <= tb) {
            tb = t;
            Eigen::Vector3d n = (ray.origin_W + t * ray.dir_W - s.c).normalized();
            if (n.dot(ray.dir_W) > 0) n = -n;
            best = Make(ray, t, n, id, s.material);
            break;
          }
        }
      }
      ++id;
    }
    return best;
  }
  bool Occluded(const render::Ray& ray) const override { return Intersect(ray).valid; }
  void IntersectBatch(std::span<const render::Ray> rays, std::span<render::Hit> hits,
                      const render::BatchOptions& = {}) const override {
    for (size_t i = 0; i < rays.size(); ++i) hits[i] = Intersect(rays[i]);
  }
  render::ClosestPoint Closest(const Eigen::Vector3d&, double) const override { return {}; }
  const scenes::Scene& scene() const override { return scene_; }
  std::size_t triangle_count() const override { return 0; }

 private:
  int Count() const { return static_cast<int>(planes_.size() + spheres_.size()); }
  static render::Hit Make(const render::Ray& ray, double t, const Eigen::Vector3d& n, int id, int mat) {
    render::Hit h;
    h.valid = true;
    h.distance_m = t;
    h.point_W = ray.origin_W + t * ray.dir_W;
    h.normal_W = n;
    h.object_id = id;
    h.material_id = mat;
    h.primitive_id = 0;
    return h;
  }
  scenes::Scene scene_;
  std::vector<PlaneObj> planes_;
  std::vector<SphereObj> spheres_;
};

}  // namespace seatwin::sensors::laser::testing
