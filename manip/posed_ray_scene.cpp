#include "manip/posed_ray_scene.h"

namespace seatwin::manip {

PosedRayScene::PosedRayScene(const render::PosedScene& posed, const scenes::Scene& static_W,
                             const std::vector<scenes::Scene>& instances_I)
    : posed_(posed) {
  index_.materials.clear();  // (a default Scene holds one default material)
  const auto append = [&](const scenes::Scene& part) {
    const int material_offset = static_cast<int>(index_.materials.size());
    index_.materials.insert(index_.materials.end(), part.materials.begin(), part.materials.end());
    for (const scenes::SceneObject& object : part.objects) {
      index_.objects.push_back({object.name, object.material_id + material_offset, {}});
      triangles_ += object.mesh.triangles.size();
    }
  };
  append(static_W);
  for (const scenes::Scene& instance : instances_I) append(instance);
}

}  // namespace seatwin::manip
