#include "test_utils/analytic_meshes.h"

#include <cmath>
#include <numbers>
#include <string>

namespace seatwin::test {
namespace {
constexpr double kPi = std::numbers::pi;
int Add(scenes::TriangleMesh* m, double x, double y, double z) {
  m->vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return static_cast<int>(m->vertices.size()) - 1;
}
}  // namespace

scenes::TriangleMesh MakeTestPlane(double depth_m, double half_m, int n) {
  scenes::TriangleMesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) Add(&m, -half_m + 2 * half_m * i / n, -half_m + 2 * half_m * j / n, depth_m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = (i + 1) * (n + 1) + j, c = b + 1, d = a + 1;
      m.triangles.emplace_back(a, d, c);  // ŷ × x̂ = −ẑ: up
      m.triangles.emplace_back(a, c, b);
    }
  return m;
}

scenes::TriangleMesh MakeTestSphere(const Eigen::Vector3d& c, double r, int segments) {
  scenes::TriangleMesh m;
  const int stacks = segments / 2;
  const int top = Add(&m, c.x(), c.y(), c.z() - r), bottom = Add(&m, c.x(), c.y(), c.z() + r);
  for (int i = 1; i < stacks; ++i) {
    const double th = kPi * i / stacks;  // from the −z pole
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      Add(&m, c.x() + r * std::sin(th) * std::cos(ph), c.y() + r * std::sin(th) * std::sin(ph),
          c.z() - r * std::cos(th));
    }
  }
  auto ring = [&](int i, int j) { return 2 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    m.triangles.emplace_back(top, ring(1, j + 1), ring(1, j));
    m.triangles.emplace_back(bottom, ring(stacks - 1, j), ring(stacks - 1, j + 1));
    for (int i = 1; i + 1 < stacks; ++i)
      m.triangles.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)),
          m.triangles.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
  }
  return m;
}

scenes::TriangleMesh MakeTestCylinder(double cx, double cy, double r, double z0, double z1, int segments) {
  scenes::TriangleMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * kPi * j / segments;
      Add(&m, cx + r * std::cos(a), cy + r * std::sin(a), k == 0 ? z0 : z1);
    }
  const int c0 = Add(&m, cx, cy, z0), c1 = Add(&m, cx, cy, z1);
  for (int j = 0; j < segments; ++j) {
    const int a = j, b = (j + 1) % segments, c = segments + b, d = segments + j;
    m.triangles.emplace_back(a, b, c);
    m.triangles.emplace_back(a, c, d);
    m.triangles.emplace_back(c0, b, a);
    m.triangles.emplace_back(c1, d, c);
  }
  return m;
}

scenes::Scene SceneOf(std::initializer_list<scenes::TriangleMesh> meshes) {
  scenes::Scene s;
  int k = 0;
  for (const auto& m : meshes) {
    scenes::SceneObject o;
    o.name = "object" + std::to_string(k++);
    o.mesh = m;
    s.objects.push_back(o);
  }
  return s;
}

}  // namespace seatwin::test
