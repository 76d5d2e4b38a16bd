// glTF: export → import round trip (vertices, triangles, materials), a hand-written .gltf with a node
// transform, the Y-up → NED rotation, and clean errors for corrupt or unsupported files.
#include "scenes/gltf_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scenes/mesh_builders.h"
#include "scenes/scene_utils.h"
#include "scenes/tank.h"
#include "sim/error.h"

namespace seatwin::scenes {
namespace {

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("seatwin_gltf_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

TEST(GltfIoTest, GltfToNedIsAProperRotationMappingUpToMinusDown) {
  const Eigen::Matrix3d R = GltfToNed();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  EXPECT_TRUE((R * R.transpose()).isIdentity(1e-15));
  EXPECT_EQ(R * Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, -1));  // up → −down
  EXPECT_EQ(R * Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0));   // forward → north
  EXPECT_EQ(R * Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 0));  // right → east
}

TEST(GltfIoTest, ExportImportRoundTripIsExact) {
  Scene s = GenerateTank(TankConfig{}, 0);
  const std::string path = TempPath("tank.glb");
  ExportGlb(s, path);
  const Scene back = ImportGltf(path);
  ASSERT_EQ(back.objects.size(), s.objects.size());
  EXPECT_EQ(back.materials, s.materials);
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    EXPECT_EQ(back.objects[i].name, s.objects[i].name);
    EXPECT_EQ(back.objects[i].material_id, s.objects[i].material_id);
    EXPECT_EQ(back.objects[i].mesh, s.objects[i].mesh) << s.objects[i].name;
  }
  EXPECT_EQ(SceneHash(back), SceneHash(s));
}

// one triangle (0,0,0), (1,0,0), (0,0,1) in glTF coordinates, under a node translated by (2, 3, 4) and
// rotated 90° about +Y; indices as u16, positions float
constexpr const char* kTriangleGltf = R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"name": "parent", "translation": [2, 3, 4], "children": [1]},
            {"name": "tri", "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476], "mesh": 0}],
  "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": [{"name": "steel", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1]},
                 "extras": {"seatwin": {"backscatter_mu_db": -11.5}}}],
  "buffers": [{"byteLength": 44,
    "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAAAAAIA/AAABAAIAAAA="}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,0,1]},
                {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]
})";

TEST(GltfIoTest, HandWrittenGltfLandsAtTheNodePose) {
  const std::string path = TempPath("triangle.gltf");
  WriteFile(path, kTriangleGltf);
  const Scene s = ImportGltf(path);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "tri");
  ASSERT_EQ(s.objects[0].mesh.vertices.size(), 3u);
  // glTF: R_y(90°) maps (1,0,0) → (0,0,−1) and (0,0,1) → (1,0,0); then + (2,3,4); then NED
  const Eigen::Vector3d expect_G[3] = {{2, 3, 4}, {2, 3, 3}, {3, 3, 4}};
  for (int k = 0; k < 3; ++k)
    EXPECT_LT((s.objects[0].mesh.vertices[k].cast<double>() - GltfToNed() * expect_G[k]).norm(), 1e-6) << k;
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "steel");
  EXPECT_NEAR(s.materials[0].reflectance, 0.4, 1e-12);  // mean of the base colour
  EXPECT_NEAR(s.materials[0].backscatter_mu_db, -11.5, 1e-12);
}

TEST(GltfIoTest, CorruptFilesAreInputErrorsNamingTheFile) {
  const std::string garbage = TempPath("garbage.glb");
  WriteFile(garbage, "this is not a glb file at all");
  try {
    (void)ImportGltf(garbage);
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.glb"), std::string::npos) << e.what();
  }
  const std::string bad_json = TempPath("bad.gltf");
  WriteFile(bad_json, "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [ ");
  EXPECT_THROW((void)ImportGltf(bad_json), sim::InputError);
  // an index out of range
  std::string text = kTriangleGltf;
  text.replace(text.find("AAABAAIA"), 8, "AAABAAkA");  // indices 0, 1, 9
  const std::string bad_index = TempPath("bad_index.gltf");
  WriteFile(bad_index, text);
  try {
    (void)ImportGltf(bad_index);
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_index.gltf"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)ImportGltf(TempPath("missing.glb")), sim::InputError);
}

TEST(GltfIoTest, RequiredExtensionsAreRejected) {
  std::string text = kTriangleGltf;
  text.replace(text.find("\"scene\": 0,"), 11,
               "\"scene\": 0, \"extensionsUsed\": [\"KHR_draco_mesh_compression\"], "
               "\"extensionsRequired\": [\"KHR_draco_mesh_compression\"],");
  const std::string path = TempPath("draco.gltf");
  WriteFile(path, text);
  try {
    (void)ImportGltf(path);
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("KHR_draco_mesh_compression"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace seatwin::scenes
