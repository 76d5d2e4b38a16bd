#pragma once
/// @file
/// The immutable world: triangle meshes in the world frame W (NED, metres), materials and object ids.
///
/// A `Scene` is plain data, built once (by a generator, a glTF import or by hand) and never modified after
/// it is handed to `render::RayScene::Build`. Vertex positions are single precision (the precision Embree
/// traces in); each object carries its object id (index in `objects`) and one material id (index in
/// `materials`).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace seatwin::scenes {

/// Surface properties at the laser wavelength and at the sonar frequency.
struct Material {
  std::string name = "default";
  double reflectance = 0.5;          ///< Lambertian albedo at the laser wavelength, [0, 1]
  double specular = 0.0;             ///< Phong specular weight, [0, 1]
  double specular_exponent = 20.0;   ///< Phong exponent, > 0
  double backscatter_mu_db = -27.0;  ///< Lambert's μ (dB): BS = μ + 10·log10(cos²θ_inc)
  bool operator==(const Material&) const = default;
};

/// An indexed triangle mesh; positions in metres in the frame stated by the owner (W inside a Scene).
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< counter-clockwise seen from outside (normal = (b−a)×(c−a))
  bool operator==(const TriangleMesh&) const = default;
};

/// One named object of the world.
struct SceneObject {
  std::string name;
  int material_id = 0;  ///< index into Scene::materials
  TriangleMesh mesh;    ///< vertices in W
  bool operator==(const SceneObject&) const = default;
};

/// The world: objects (object id = index) and materials (material id = index).
struct Scene {
  std::vector<Material> materials{Material{}};
  std::vector<SceneObject> objects;
  bool operator==(const Scene&) const = default;
};

}  // namespace seatwin::scenes
