// The generators: determinism (same seed → same hash, other seed → other hash), pockmark depth and
// diameter measured on the mesh, prism angles and edge measured on the mesh, tile seams.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "render/ray_scene.h"
#include "scenes/harbour.h"
#include "scenes/pipes.h"
#include "scenes/scene_utils.h"
#include "scenes/seabed.h"
#include "scenes/tank.h"
#include "sim/error.h"

namespace seatwin::scenes {
namespace {

constexpr double kPi = std::numbers::pi;

SeabedConfig SmallSeabed() {
  SeabedConfig c;
  c.extent_m = {120.0, 100.0};
  c.resolution_m = 1.0;
  c.tile_size_m = 50.0;
  c.boulders = 5;
  c.cliff_offset_m = 20.0;
  c.ridge_start_m = {-40.0, -30.0};
  c.ridge_length_m = 70.0;
  return c;
}

TEST(GeneratorsTest, SameSeedSameMeshOtherSeedOtherMesh) {
  const SeabedConfig c = SmallSeabed();
  EXPECT_EQ(SceneHash(GenerateSeabed(c, 7)), SceneHash(GenerateSeabed(c, 7)));
  EXPECT_NE(SceneHash(GenerateSeabed(c, 7)), SceneHash(GenerateSeabed(c, 8)));
  EXPECT_EQ(SceneHash(GenerateHarbour(HarbourConfig{}, 3)), SceneHash(GenerateHarbour(HarbourConfig{}, 3)));
  EXPECT_NE(SceneHash(GenerateHarbour(HarbourConfig{}, 3)), SceneHash(GenerateHarbour(HarbourConfig{}, 4)));
  EXPECT_EQ(SceneHash(GeneratePipes(PipesConfig{}, 3)), SceneHash(GeneratePipes(PipesConfig{}, 3)));
  EXPECT_EQ(SceneHash(GenerateTank(TankConfig{}, 3)), SceneHash(GenerateTank(TankConfig{}, 3)));
}

TEST(GeneratorsTest, SeabedTilesAreWatertightAndSampleTheDepthFunction) {
  const SeabedConfig c = SmallSeabed();
  const Scene s = GenerateSeabed(c, 11);
  // 120 × 100 cells in tiles of 50: 3 × 2 tiles + boulders
  ASSERT_EQ(s.objects.size(), 7u);
  EXPECT_EQ(s.objects[0].name, "tile_0_0");
  EXPECT_EQ(s.objects.back().name, "boulders");
  std::size_t tris = 0;
  for (std::size_t i = 0; i + 1 < s.objects.size(); ++i) tris += s.objects[i].mesh.triangles.size();
  EXPECT_EQ(tris, 2u * 120 * 100);
  // the vertices are the depth function at the grid points
  const auto& v = s.objects[0].mesh.vertices[5 * 51 + 7];
  EXPECT_FLOAT_EQ(v.x(), -60.0f + 5.0f);
  EXPECT_FLOAT_EQ(v.y(), -50.0f + 7.0f);
  EXPECT_FLOAT_EQ(v.z(), static_cast<float>(SeabedDepth(c, 11, -55.0, -43.0)));
  // no ray leaks through the seams between tiles (the grid lines x = −10, y = 0)
  auto rs = render::RayScene::Build(s);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    render::Ray r;
    r.origin_W = Eigen::Vector3d(-10.0, -49.0 + 0.245 * k, 0.0);
    r.dir_W = Eigen::Vector3d(0, 0, 1);
    hits += rs->Intersect(r).valid ? 1 : 0;
    r.origin_W = Eigen::Vector3d(-59.0 + 0.29 * k, 0.0, 0.0);
    hits += rs->Intersect(r).valid ? 1 : 0;
  }
  EXPECT_EQ(hits, 800);
}

TEST(GeneratorsTest, PockmarkDepthAndDiameterMeasuredOnTheMesh) {
  SeabedConfig c;
  c.extent_m = {80.0, 80.0};
  c.resolution_m = 0.25;
  c.relief_m = 0.0;
  c.random_pockmarks = 0;
  c.boulders = 0;
  c.cliff = false;
  c.lava_ridge = false;
  c.depth_m = 30.0;
  const PockmarkConfig pm{Eigen::Vector2d(3.0, -2.0), 30.0, 3.5};
  c.pockmarks = {pm};
  auto rs = render::RayScene::Build(GenerateSeabed(c, 1));
  auto depth_at = [&](double x, double y) {
    render::Ray r;
    r.origin_W = Eigen::Vector3d(x, y, 0.0);
    r.dir_W = Eigen::Vector3d::UnitZ();
    const render::Hit h = rs->Intersect(r);
    EXPECT_TRUE(h.valid);
    return h.point_W.z();
  };
  // depth: centre vs the flat surroundings
  EXPECT_NEAR(depth_at(3.0, -2.0) - depth_at(30.0, 30.0), 3.5, 1e-4);
  // diameter: along 8 directions, the radius where the surface leaves the flat seabed by 1 mm
  for (int k = 0; k < 8; ++k) {
    const double a = kPi / 4 * k + 0.1;
    double r_edge = 0;
    for (double r = 0; r < 20.0; r += 0.01)
      if (depth_at(3.0 + r * std::cos(a), -2.0 + r * std::sin(a)) - 30.0 > 1e-3) r_edge = r;
    // 1 mm of a 3.5 m raised-cosine bowl is 1.1% of R short of the rim; allow one grid cell more
    EXPECT_NEAR(2 * r_edge, pm.diameter_m, 2 * (0.012 * 15.0 + 0.25)) << k;
  }
}

TEST(GeneratorsTest, PrismAnglesAndEdgeMeasuredOnTheMesh) {
  const Scene tank = GenerateTank(TankConfig{}, 0);
  const SceneObject* prism = nullptr;
  for (const auto& o : tank.objects)
    if (o.name == "prism") prism = &o;
  ASSERT_NE(prism, nullptr);
  // distinct face normals: base (+z, down onto the floor), two slanted faces, two end faces (±y)
  std::vector<Eigen::Vector3d> normals;
  for (const auto& t : prism->mesh.triangles) {
    const Eigen::Vector3d a = prism->mesh.vertices[t.x()].cast<double>(),
                          b = prism->mesh.vertices[t.y()].cast<double>(),
                          c = prism->mesh.vertices[t.z()].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    bool seen = false;
    for (const auto& m : normals) seen = seen || (m - n).norm() < 1e-4;
    if (!seen) normals.push_back(n);
  }
  ASSERT_EQ(normals.size(), 5u);
  std::vector<Eigen::Vector3d> side;
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  for (const auto& n : normals) {
    if (std::abs(n.y()) > 0.99) continue;  // end faces
    if (n.z() > 0.99)
      base = n;
    else
      side.push_back(n);
  }
  ASSERT_EQ(side.size(), 2u);
  // interior dihedral angle = 180° − angle between outward normals
  auto interior_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return 180.0 - std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / kPi;
  };
  EXPECT_NEAR(interior_deg(base, side[0]), 58.0, 1e-3);
  EXPECT_NEAR(interior_deg(base, side[1]), 58.0, 1e-3);
  EXPECT_NEAR(interior_deg(side[0], side[1]), 64.0, 1e-3);
  // the 200 mm edge: the two base corners of one end face
  std::vector<Eigen::Vector3d> base_pts;
  for (const auto& v : prism->mesh.vertices)
    if (std::abs(v.z() - 5.0f) < 1e-6 && v.y() < 0) base_pts.push_back(v.cast<double>());
  ASSERT_EQ(base_pts.size(), 2u);
  EXPECT_NEAR((base_pts[0] - base_pts[1]).norm(), 0.200, 1e-6);
}

TEST(GeneratorsTest, GaugeBlocksHaveTheirLengths) {
  const Scene tank = GenerateTank(TankConfig{}, 0);
  int found = 0;
  for (const auto& o : tank.objects) {
    for (double len : {0.020, 0.050, 0.100}) {
      if (o.name != "gauge_" + std::to_string(static_cast<int>(std::lround(len * 1000))) + "mm") continue;
      const Aabb b = Bounds(o.mesh);
      EXPECT_NEAR(b.max.x() - b.min.x(), len, 1e-6);
      EXPECT_NEAR(b.max.z(), 5.0, 1e-6);  // lying on the floor
      ++found;
    }
  }
  EXPECT_EQ(found, 3);
}

TEST(GeneratorsTest, PropellerIs100mmAcross) {
  const Scene tank = GenerateTank(TankConfig{}, 0);
  for (const auto& o : tank.objects) {
    if (o.name != "propeller") continue;
    // blade tips: the farthest vertices from the hub axis (x axis through (·, 0, 4.7)), leaving out the
    // 5 mm post standing on the floor under the hub (the vertical line x = −0.5, y = 0)
    double r_max = 0;
    for (const auto& v : o.mesh.vertices)
      if (std::hypot(v.x() + 0.5, v.y()) > 0.0055) r_max = std::max(r_max, std::hypot(v.y() - 0.0, v.z() - 4.7));
    EXPECT_NEAR(2 * r_max, 0.100, 0.002);
    return;
  }
  FAIL() << "no propeller";
}

TEST(GeneratorsTest, HarbourWallsAreVerticalAtTheirFaces) {
  const HarbourConfig c;
  auto rs = render::RayScene::Build(GenerateHarbour(c, 5));
  // horizontal rays towards the main wall face y = 0 from the water
  for (double z : {1.0, 4.0, 8.0}) {
    render::Ray r;
    r.origin_W = Eigen::Vector3d(30.0, 5.0, z);
    r.dir_W = Eigen::Vector3d(0, -1, 0);
    const render::Hit h = rs->Intersect(r);
    ASSERT_TRUE(h.valid);
    EXPECT_NEAR(h.distance_m, 5.0, 1e-6);
    EXPECT_NEAR(h.normal_W.y(), 1.0, 1e-9);
  }
  // the seabed in front of the corner (inside the breakwater's foot) is the documented depth function
  render::Ray down;
  down.origin_W = Eigen::Vector3d(10.0, 20.0, 0.0);
  down.dir_W = Eigen::Vector3d::UnitZ();
  const render::Hit h = rs->Intersect(down);
  ASSERT_TRUE(h.valid);
  EXPECT_NEAR(h.point_W.z(), HarbourSeabedDepth(c, 5, 10.0, 20.0), 0.05);
}

TEST(GeneratorsTest, InvalidConfigsAreInputErrors) {
  SeabedConfig c = SmallSeabed();
  c.resolution_m = 0.001;
  EXPECT_THROW((void)GenerateSeabed(c, 1), sim::InputError);
  c = SmallSeabed();
  c.pockmark_depth_range_m = {3.0, 1.0};
  EXPECT_THROW((void)GenerateSeabed(c, 1), sim::InputError);
  PipesConfig p;
  p.bend_radius_m = 0.05;
  EXPECT_THROW((void)GeneratePipes(p, 1), sim::InputError);
}

}  // namespace
}  // namespace seatwin::scenes
