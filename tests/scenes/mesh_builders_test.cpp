// Closed builder meshes: outward winding (positive signed volume) and the analytic volume within the
// tessellation error; every edge shared by exactly two triangles (watertight).
#include "scenes/mesh_builders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

namespace seatwin::scenes {
namespace {

constexpr double kPi = std::numbers::pi;

double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t.x()].cast<double>(), b = m.vertices[t.y()].cast<double>(),
                          c = m.vertices[t.z()].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

bool Watertight(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : directed)
    if (n != 1 || directed.count({e.second, e.first}) != 1) return false;
  return true;
}

TEST(MeshBuildersTest, BoxVolumeAndWinding) {
  const TriangleMesh m = MakeBox({1.0, 2.0, 3.0});
  EXPECT_NEAR(SignedVolume(m), 6.0, 1e-6);
  EXPECT_TRUE(Watertight(m));
}

TEST(MeshBuildersTest, CylinderVolumeIsThePolygonPrism) {
  const int n = 40;
  const TriangleMesh m = MakeCylinder(0.5, 2.0, n);
  EXPECT_NEAR(SignedVolume(m), 0.5 * n * 0.25 * std::sin(2 * kPi / n) * 2.0, 1e-5);
  EXPECT_TRUE(Watertight(m));
}

TEST(MeshBuildersTest, SphereAndTorusVolumes) {
  const TriangleMesh s = MakeSphere(1.0, 64);
  EXPECT_NEAR(SignedVolume(s), 4.0 / 3.0 * kPi, 0.03);  // inscribed polyhedron: ~0.4% less
  EXPECT_TRUE(Watertight(s));
  const TriangleMesh t = MakeTorus(1.0, 0.2, 2 * kPi, 64, 32);
  EXPECT_NEAR(SignedVolume(t), 2 * kPi * kPi * 1.0 * 0.04, 0.01);
  EXPECT_TRUE(Watertight(t));
  const TriangleMesh q = MakeTorus(1.0, 0.2, kPi / 2, 32, 32);
  EXPECT_NEAR(SignedVolume(q), 0.25 * 2 * kPi * kPi * 1.0 * 0.04, 0.005);
}

TEST(MeshBuildersTest, PrismRevolutionLoftAreClosedAndOutward) {
  const TriangleMesh p = MakePrism({{0, 0}, {2, 0}, {0, 1}}, 3.0);
  EXPECT_NEAR(SignedVolume(p), 3.0, 1e-6);
  EXPECT_TRUE(Watertight(p));
  // a cone: r from 1 to 0 over height 2
  const TriangleMesh c = MakeRevolution({{0, 0}, {1, 0}, {0, 2}}, 128);
  EXPECT_NEAR(SignedVolume(c), kPi * 2.0 / 3.0, 0.01);
  EXPECT_TRUE(Watertight(c));
  // an open-ended revolution is capped
  const TriangleMesh tube = MakeRevolution({{1, 0}, {1, 1}}, 64);
  EXPECT_GT(SignedVolume(tube), 3.1);
  EXPECT_TRUE(Watertight(tube));
  std::vector<std::vector<Eigen::Vector3d>> loops;
  for (int k = 0; k < 3; ++k) {
    std::vector<Eigen::Vector3d> l;
    for (int j = 0; j < 4; ++j) l.emplace_back(std::cos(kPi / 2 * j), std::sin(kPi / 2 * j), k);
    loops.push_back(l);
  }
  const TriangleMesh loft = MakeLoft(loops);
  EXPECT_NEAR(SignedVolume(loft), 2.0 * 2.0, 1e-6);  // a square of area 2, height 2
}

TEST(MeshBuildersTest, HeightFieldFacesUp) {
  const TriangleMesh h = MakeHeightField(0, 0, 1, 1, 3, 4, [](double x, double y) { return 5.0 + 0.1 * x - 0.2 * y; });
  ASSERT_EQ(h.triangles.size(), 2u * 2 * 3);
  for (const auto& t : h.triangles) {
    const Eigen::Vector3d a = h.vertices[t.x()].cast<double>(), b = h.vertices[t.y()].cast<double>(),
                          c = h.vertices[t.z()].cast<double>();
    EXPECT_LT((b - a).cross(c - a).z(), 0.0);  // normal towards −z (up in NED)
  }
  EXPECT_FLOAT_EQ(h.vertices[1 * 4 + 2].z(), static_cast<float>(5.0 + 0.1 - 0.4));
}

}  // namespace
}  // namespace seatwin::scenes
