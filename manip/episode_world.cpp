// The manipulator episode's true world (manip/episode.h): the tank's slabs, its scene, and the map's score against it.
#include <cmath>

#include "manip/arm_scene.h"
#include "manip/episode.h"
#include "scenes/mesh_builders.h"

namespace seatwin::manip {

std::vector<WorldShape> TankShapes(const Eigen::Vector3d& L, double w) {
  const auto slab = [](const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector3d& centre) {
    WorldShape s;
    s.link = name;
    s.kind = ShapeKind::kBox;
    s.size = size;
    s.X_LS = Eigen::Isometry3d(Eigen::Translation3d(centre));
    return s;
  };
  const double X = L.x(), Y = L.y(), Z = L.z();
  return {slab("floor", {X + 2 * w, Y + 2 * w, w}, {X / 2, Y / 2, -w / 2}),
          slab("wall_x0", {w, Y + 2 * w, Z}, {-w / 2, Y / 2, Z / 2}),
          slab("wall_x1", {w, Y + 2 * w, Z}, {X + w / 2, Y / 2, Z / 2}),
          slab("wall_y0", {X, w, Z}, {X / 2, -w / 2, Z / 2}), slab("wall_y1", {X, w, Z}, {X / 2, Y + w / 2, Z / 2})};
}

scenes::Scene WorldScene(const std::vector<WorldShape>& world, std::size_t tank_shapes, int segments) {
  scenes::Scene scene;
  scene.materials = {scenes::Material{"tank"}, scenes::Material{"obstacle"}};
  for (std::size_t i = 0; i < world.size(); ++i) {
    scenes::SceneObject object{world[i].link, i < tank_shapes ? 0 : 1, {}};
    WorldShape in_W = world[i];
    scenes::AppendMesh(&object.mesh, ShapeMesh(in_W, segments));  // ShapeMesh places it at X_LS = X_WS
    scene.objects.push_back(std::move(object));
  }
  return scene;
}

MapScore ScoreMap(const OccupancyMap& map, const std::vector<WorldShape>& world, const Eigen::AlignedBox3d& box_W) {
  MapScore score;
  const double res = map.resolution_m();
  const Eigen::Vector3d lo = map.VoxelCentre(box_W.min()), hi = map.VoxelCentre(box_W.max());
  const Eigen::Vector3i n = ((hi - lo) / res).array().round().cast<int>() + 1;
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d c = lo + res * Eigen::Vector3d(i, j, k);
        // truly occupied: the half-open voxel [c − h, c + h) meets a solid (exact for axis-aligned boxes: the
        // centre nudged towards the voxel's lower corner, within h of the solid)
        const Eigen::Vector3d probe = c - Eigen::Vector3d::Constant(1e-9);
        bool solid = false;
        for (std::size_t s = 0; s < world.size() && !solid; ++s) {
          solid = InsideShape(world[s], world[s].X_LS, probe, res / 2);
        }
        const Occupancy o = map.Query(c);
        if (o == Occupancy::kUnknown) {
          ++score.unknown;
        } else if ((o == Occupancy::kOccupied) == solid) {
          ++score.right;
        } else {
          ++score.wrong;
          score.free_in_solid += solid;
          score.occupied_in_free += !solid;
        }
      }
    }
  }
  return score;
}

}  // namespace seatwin::manip
