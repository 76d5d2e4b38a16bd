#include "scenes/scene_utils.h"

#include <cstring>
#include <utility>

namespace seatwin::scenes {
namespace {

struct Fnv {
  std::uint64_t h = 14695981039346656037ull;
  void Bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  void U64(std::uint64_t v) { Bytes(&v, sizeof v); }
  void F64(double v) { Bytes(&v, sizeof v); }
  void Str(const std::string& s) {
    U64(s.size());
    Bytes(s.data(), s.size());
  }
};

}  // namespace

std::uint64_t SceneHash(const Scene& scene) {
  Fnv f;
  f.U64(scene.materials.size());
  for (const Material& m : scene.materials) {
    f.Str(m.name);
    f.F64(m.reflectance);
    f.F64(m.specular);
    f.F64(m.specular_exponent);
    f.F64(m.backscatter_mu_db);
  }
  f.U64(scene.objects.size());
  for (const SceneObject& o : scene.objects) {
    f.Str(o.name);
    f.U64(static_cast<std::uint64_t>(o.material_id));
    f.U64(o.mesh.vertices.size());
    // bit patterns, component by component (no padding in Vector3f/Vector3i, but stay explicit)
    for (const auto& v : o.mesh.vertices) f.Bytes(v.data(), 3 * sizeof(float));
    f.U64(o.mesh.triangles.size());
    for (const auto& t : o.mesh.triangles) f.Bytes(t.data(), 3 * sizeof(int));
  }
  return f.h;
}

Aabb Bounds(const TriangleMesh& mesh) {
  Aabb b;
  for (const auto& v : mesh.vertices) b.Extend(v.cast<double>());
  return b;
}

Aabb Bounds(const Scene& scene) {
  Aabb b;
  for (const auto& o : scene.objects)
    for (const auto& v : o.mesh.vertices) b.Extend(v.cast<double>());
  return b;
}

std::size_t TriangleCount(const Scene& scene) {
  std::size_t n = 0;
  for (const auto& o : scene.objects) n += o.mesh.triangles.size();
  return n;
}

Material MakeMaterial(const std::string& name, double reflectance, double backscatter_mu_db, double specular) {
  Material m;
  m.name = name;
  m.reflectance = reflectance;
  m.backscatter_mu_db = backscatter_mu_db;
  m.specular = specular;
  return m;
}

int AddMaterial(Scene* scene, const Material& material) {
  for (std::size_t i = 0; i < scene->materials.size(); ++i)
    if (scene->materials[i] == material) return static_cast<int>(i);
  scene->materials.push_back(material);
  return static_cast<int>(scene->materials.size()) - 1;
}

void AppendScene(Scene* dst, Scene&& src, const Eigen::Isometry3d& X_WO, const std::string& name_prefix) {
  const bool identity = X_WO.matrix() == Eigen::Matrix4d::Identity();
  for (SceneObject& o : src.objects) {
    SceneObject out;
    out.name = name_prefix + o.name;
    out.material_id = AddMaterial(dst, src.materials.at(static_cast<std::size_t>(o.material_id)));
    out.mesh = std::move(o.mesh);
    // map the vertices in place (exact copy when X_WO is the identity)
    if (!identity)
      for (auto& v : out.mesh.vertices) v = (X_WO * v.cast<double>()).cast<float>();
    dst->objects.push_back(std::move(out));
  }
}

}  // namespace seatwin::scenes
