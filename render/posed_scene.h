#pragma once
/// @file
/// A scene with a static part and posed instances (issue 21: the arm's links move with its joints, so the
/// scanner sees the arm). Every instance is a `scenes::Scene` in its own frame I, built once into a RayScene;
/// `SetPose(k, X_WI)` re-poses it per step without rebuilding anything. Queries answer as one RayScene over the
/// static part plus every instance at its current pose would:
///
///   ray in I:  o_I = X_IW o_W,  d_I = R_IW d_W  (t unchanged: X_WI is rigid, d stays unit)
///   hit in W:  point_W = o_W + t d_W,  normal_W = R_WI normal_I
///
/// and the closest hit over the parts wins (the static part on exact ties, then the lower instance).
/// Ids: objects and materials are numbered as in the equivalent single scene — the static part's first, then
/// instance 0's, instance 1's, … (object id of instance k's object j = static objects + Σ_{i<k} objects_i + j;
/// material ids likewise over the materials lists).
///
/// Thread-safety: queries are const and may run concurrently; `SetPose` must not overlap a query.

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "render/ray_scene.h"
#include "scenes/scene.h"

namespace seatwin::render {

class PosedScene {
 public:
  /// Builds the static part (in W) and every instance (in its frame I); every instance starts at X_WI = identity.
  /// @throws sim::InputError as RayScene::Build
  PosedScene(const scenes::Scene& static_W, const std::vector<scenes::Scene>& instances_I);

  int instance_count() const { return static_cast<int>(instances_.size()); }

  /// Re-poses instance k. @pre 0 <= k < instance_count(), X_WI rigid
  void SetPose(int k, const Eigen::Isometry3d& X_WI);
  const Eigen::Isometry3d& pose(int k) const { return instances_[k].X_WI; }

  Hit Intersect(const Ray& ray_W) const;
  bool Occluded(const Ray& ray_W) const;

  /// Intersect over many rays (each part traced as one batch). @pre hits.size() == rays.size()
  void IntersectBatch(std::span<const Ray> rays_W, std::span<Hit> hits, const BatchOptions& options = {}) const;

 private:
  struct Instance {
    std::unique_ptr<RayScene> scene;
    Eigen::Isometry3d X_WI = Eigen::Isometry3d::Identity();
    int object_offset = 0;
    int material_offset = 0;
  };
  Ray ToInstance(const Instance& instance, const Ray& ray_W, double t_max_m) const;
  Hit ToWorld(const Instance& instance, const Ray& ray_W, const Hit& hit_I) const;

  std::unique_ptr<RayScene> static_;  ///< nullptr when the static part has no objects
  std::vector<Instance> instances_;
};

}  // namespace seatwin::render
