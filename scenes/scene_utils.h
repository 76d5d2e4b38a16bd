#pragma once
/// @file
/// Whole-scene helpers: content hash, bounds, counts, and merging one scene into another under a rigid
/// transform (how `BuildWorld` places generated or imported objects in W).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <string>

#include "scenes/scene.h"

namespace seatwin::scenes {

/// Axis-aligned bounds in the scene's frame (W), metres; empty when min > max.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return (min.array() > max.array()).any(); }
  void Extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};

/// 64-bit FNV-1a hash of everything in the scene (names, materials, vertex bits, indices): equal scenes
/// hash equal on every platform; any change of one vertex bit changes it.
std::uint64_t SceneHash(const Scene& scene);

/// Bounds of all vertices of one mesh / of the scene.
Aabb Bounds(const TriangleMesh& mesh);
Aabb Bounds(const Scene& scene);

/// Number of triangles over all objects.
std::size_t TriangleCount(const Scene& scene);

/// Appends the objects of `src` (frame O) to `dst` (frame W) with vertices mapped by X_WO, their names
/// prefixed with `name_prefix` (e.g. "harbour/"), and their materials merged into dst's (identical materials
/// are shared, others appended).
void AppendScene(Scene* dst, Scene&& src, const Eigen::Isometry3d& X_WO, const std::string& name_prefix);

/// A material with the given name, Lambertian reflectance [0, 1], Lambert μ (dB) and specular weight.
Material MakeMaterial(const std::string& name, double reflectance, double backscatter_mu_db, double specular = 0.0);

/// Index of `material` in `scene->materials`, appending it when no equal one exists.
int AddMaterial(Scene* scene, const Material& material);

}  // namespace seatwin::scenes
