#pragma once
// Small hand-built scenes for the vehicle tests: a gridded flat seabed and a vertical wall.
#include <Eigen/Core>

#include "scenes/scene.h"

namespace seatwin::vehicle::testing {

// adds a rectangle p0 + a·u + b·v, a, b ∈ [0, 1], as an n×n grid of triangle pairs (normal u × v)
inline void AddQuadGrid(scenes::Scene* scene, const Eigen::Vector3f& p0, const Eigen::Vector3f& u,
                        const Eigen::Vector3f& v, int n, const char* name) {
  scenes::SceneObject obj;
  obj.name = name;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) obj.mesh.vertices.push_back(p0 + (float(i) / n) * u + (float(j) / n) * v);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      obj.mesh.triangles.push_back({a, b, d});
      obj.mesh.triangles.push_back({a, d, c});
    }
  }
  scene->objects.push_back(std::move(obj));
}

// a flat seabed at depth z_m over [x0, x0 + size] × [y0, y0 + size], normal facing up (−z)
inline scenes::Scene FlatSeabed(float z_m, float x0, float y0, float size, int n) {
  scenes::Scene s;
  AddQuadGrid(&s, {x0, y0, z_m}, {0.f, size, 0.f}, {size, 0.f, 0.f}, n, "seabed");
  return s;
}

// a vertical wall in the plane x = x_m facing −x, spanning y ∈ [−h, h], z ∈ [0, 2h]
inline void AddWall(scenes::Scene* s, float x_m, float h) {
  AddQuadGrid(s, {x_m, -h, 0.f}, {0.f, 0.f, 2.f * h}, {0.f, 2.f * h, 0.f}, 8, "wall");
}

}  // namespace seatwin::vehicle::testing
