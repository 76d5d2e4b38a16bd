#include "render/posed_scene.h"

#include <algorithm>

namespace seatwin::render {

PosedScene::PosedScene(const scenes::Scene& static_W, const std::vector<scenes::Scene>& instances_I) {
  if (!static_W.objects.empty()) static_ = RayScene::Build(static_W);
  int objects = static_cast<int>(static_W.objects.size());
  int materials = static_cast<int>(static_W.materials.size());
  for (const scenes::Scene& part : instances_I) {
    instances_.push_back({RayScene::Build(part), Eigen::Isometry3d::Identity(), objects, materials});
    objects += static_cast<int>(part.objects.size());
    materials += static_cast<int>(part.materials.size());
  }
}

void PosedScene::SetPose(int k, const Eigen::Isometry3d& X_WI) { instances_[k].X_WI = X_WI; }

Ray PosedScene::ToInstance(const Instance& instance, const Ray& ray_W, double t_max_m) const {
  Ray ray_I = ray_W;
  ray_I.origin_W = instance.X_WI.inverse() * ray_W.origin_W;  // o_I = X_IW o_W
  ray_I.dir_W = instance.X_WI.linear().transpose() * ray_W.dir_W;
  ray_I.t_max_m = t_max_m;
  return ray_I;
}

Hit PosedScene::ToWorld(const Instance& instance, const Ray& ray_W, const Hit& hit_I) const {
  Hit hit = hit_I;
  hit.point_W = ray_W.origin_W + hit_I.distance_m * ray_W.dir_W;
  hit.normal_W = instance.X_WI.linear() * hit_I.normal_W;
  hit.object_id += instance.object_offset;
  hit.material_id += instance.material_offset;
  return hit;
}

Hit PosedScene::Intersect(const Ray& ray_W) const {
  Hit best = static_ ? static_->Intersect(ray_W) : Hit{};
  for (const Instance& instance : instances_) {
    const double t_max = best.valid ? std::min(ray_W.t_max_m, best.distance_m) : ray_W.t_max_m;
    const Hit hit = instance.scene->Intersect(ToInstance(instance, ray_W, t_max));
    if (hit.valid && (!best.valid || hit.distance_m < best.distance_m)) best = ToWorld(instance, ray_W, hit);
  }
  return best;
}

bool PosedScene::Occluded(const Ray& ray_W) const {
  if (static_ && static_->Occluded(ray_W)) return true;
  return std::any_of(instances_.begin(), instances_.end(), [&](const Instance& instance) {
    return instance.scene->Occluded(ToInstance(instance, ray_W, ray_W.t_max_m));
  });
}

void PosedScene::IntersectBatch(std::span<const Ray> rays_W, std::span<Hit> hits, const BatchOptions& options) const {
  if (static_) {
    static_->IntersectBatch(rays_W, hits, options);
  } else {
    std::fill(hits.begin(), hits.end(), Hit{});
  }
  std::vector<Ray> rays_I(rays_W.size());
  std::vector<Hit> hits_I(rays_W.size());
  for (const Instance& instance : instances_) {
    for (std::size_t r = 0; r < rays_W.size(); ++r) {
      rays_I[r] = ToInstance(instance, rays_W[r],
                             hits[r].valid ? std::min(rays_W[r].t_max_m, hits[r].distance_m) : rays_W[r].t_max_m);
    }
    instance.scene->IntersectBatch(rays_I, hits_I, options);
    for (std::size_t r = 0; r < rays_W.size(); ++r) {
      if (hits_I[r].valid && (!hits[r].valid || hits_I[r].distance_m < hits[r].distance_m)) {
        hits[r] = ToWorld(instance, rays_W[r], hits_I[r]);
      }
    }
  }
}

}  // namespace seatwin::render
