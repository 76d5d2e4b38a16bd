#include "scenes/mesh_builders.h"

#include <cmath>
#include <numbers>

#include "sim/assert.h"
#include "sim/pose.h"

namespace seatwin::scenes {
namespace {

constexpr double kPi = std::numbers::pi;

int AddVertex(TriangleMesh* m, const Eigen::Vector3d& p) {
  m->vertices.push_back(p.cast<float>());
  return static_cast<int>(m->vertices.size()) - 1;
}

void AddTri(TriangleMesh* m, int a, int b, int c) { m->triangles.emplace_back(a, b, c); }

// quad a-b-c-d counter-clockwise seen from outside
void AddQuad(TriangleMesh* m, int a, int b, int c, int d) {
  AddTri(m, a, b, c);
  AddTri(m, a, c, d);
}

// rings of n points each, ring k+1 after ring k; quad normal = (along ring) × (towards next ring)
void StitchRings(TriangleMesh* m, int first_ring_start, int rings, int n, bool reverse) {
  for (int k = 0; k + 1 < rings; ++k) {
    for (int j = 0; j < n; ++j) {
      const int a = first_ring_start + k * n + j;
      const int b = first_ring_start + k * n + (j + 1) % n;
      const int c = first_ring_start + (k + 1) * n + (j + 1) % n;
      const int d = first_ring_start + (k + 1) * n + j;
      if (reverse)
        AddQuad(m, a, d, c, b);
      else
        AddQuad(m, a, b, c, d);
    }
  }
}

// fan cap over a ring about a centre vertex; `outward_is_ring_order` picks the winding
void CapRing(TriangleMesh* m, int ring_start, int n, const Eigen::Vector3d& centre, bool ring_order) {
  const int c = AddVertex(m, centre);
  for (int j = 0; j < n; ++j) {
    const int a = ring_start + j, b = ring_start + (j + 1) % n;
    if (ring_order)
      AddTri(m, c, a, b);
    else
      AddTri(m, c, b, a);
  }
}

}  // namespace

TriangleMesh MakeBox(const Eigen::Vector3d& size_m) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size_m;
  for (int i = 0; i < 8; ++i)
    AddVertex(&m, Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  // faces −x, +x, −y, +y, −z, +z (vertex bit 0 = x, bit 1 = y, bit 2 = z)
  AddQuad(&m, 0, 4, 6, 2);
  AddQuad(&m, 1, 3, 7, 5);
  AddQuad(&m, 0, 1, 5, 4);
  AddQuad(&m, 2, 6, 7, 3);
  AddQuad(&m, 0, 2, 3, 1);
  AddQuad(&m, 4, 5, 7, 6);
  return m;
}

TriangleMesh MakeCylinder(double radius_m, double length_m, int segments) {
  SEATWIN_DEMAND(radius_m > 0 && length_m > 0 && segments >= 3);
  TriangleMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * kPi * j / segments;
      AddVertex(&m, Eigen::Vector3d(radius_m * std::cos(a), radius_m * std::sin(a), k * length_m));
    }
  StitchRings(&m, 0, 2, segments, false);
  CapRing(&m, 0, segments, Eigen::Vector3d::Zero(), false);
  CapRing(&m, segments, segments, Eigen::Vector3d(0, 0, length_m), true);
  return m;
}

TriangleMesh MakeSphere(double radius_m, int segments) {
  SEATWIN_DEMAND(radius_m > 0 && segments >= 4);
  std::vector<Eigen::Vector2d> profile;
  const int stacks = segments / 2;
  for (int i = 0; i <= stacks; ++i) {
    const double polar = kPi - kPi * i / stacks;  // from the −z pole to the +z pole
    profile.emplace_back(i == 0 || i == stacks ? 0.0 : radius_m * std::sin(polar), radius_m * std::cos(polar));
  }
  return MakeRevolution(profile, segments);
}

TriangleMesh MakeTorus(double major_m, double minor_m, double arc_rad, int segments_major, int segments_minor) {
  SEATWIN_DEMAND(minor_m > 0 && minor_m < major_m && segments_major >= 3 && segments_minor >= 3);
  TriangleMesh m;
  const bool closed = arc_rad >= 2 * kPi - 1e-12;
  const int rings = closed ? segments_major : segments_major + 1;
  const double arc = closed ? 2 * kPi : arc_rad;
  for (int k = 0; k < rings; ++k) {
    const double u = arc * k / segments_major;
    const Eigen::Vector3d radial(std::cos(u), std::sin(u), 0.0);
    for (int j = 0; j < segments_minor; ++j) {
      const double v = 2 * kPi * j / segments_minor;
      AddVertex(&m, (major_m + minor_m * std::cos(v)) * radial + Eigen::Vector3d(0, 0, minor_m * std::sin(v)));
    }
  }
  StitchRings(&m, 0, rings, segments_minor, true);
  if (closed) {
    // last ring joins the first
    for (int j = 0; j < segments_minor; ++j) {
      const int a = (rings - 1) * segments_minor + j, b = (rings - 1) * segments_minor + (j + 1) % segments_minor;
      const int c = (j + 1) % segments_minor, d = j;
      AddQuad(&m, a, d, c, b);
    }
  } else {
    CapRing(&m, 0, segments_minor, Eigen::Vector3d(major_m, 0, 0), true);
    const Eigen::Vector3d end(major_m * std::cos(arc), major_m * std::sin(arc), 0.0);
    CapRing(&m, (rings - 1) * segments_minor, segments_minor, end, false);
  }
  return m;
}

TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile_rz_m, int segments) {
  SEATWIN_DEMAND(profile_rz_m.size() >= 2 && segments >= 3);
  TriangleMesh m;
  // interior profile points become rings; points on the axis become single pole vertices
  std::vector<int> start(profile_rz_m.size());
  std::vector<bool> pole(profile_rz_m.size());
  for (std::size_t i = 0; i < profile_rz_m.size(); ++i) {
    const double r = profile_rz_m[i].x(), z = profile_rz_m[i].y();
    pole[i] = r <= 0.0;
    start[i] = static_cast<int>(m.vertices.size());
    if (pole[i]) {
      AddVertex(&m, Eigen::Vector3d(0, 0, z));
      continue;
    }
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * kPi * j / segments;
      AddVertex(&m, Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z));
    }
  }
  for (std::size_t i = 0; i + 1 < profile_rz_m.size(); ++i) {
    for (int j = 0; j < segments; ++j) {
      const int jn = (j + 1) % segments;
      if (pole[i] && pole[i + 1]) continue;
      if (pole[i]) {
        AddTri(&m, start[i], start[i + 1] + jn, start[i + 1] + j);
      } else if (pole[i + 1]) {
        AddTri(&m, start[i] + j, start[i] + jn, start[i + 1]);
      } else {
        AddQuad(&m, start[i] + j, start[i] + jn, start[i + 1] + jn, start[i + 1] + j);
      }
    }
  }
  // cap open ends (a profile that does not start or end on the axis)
  if (!pole.front()) CapRing(&m, start.front(), segments, Eigen::Vector3d(0, 0, profile_rz_m.front().y()), false);
  if (!pole.back()) CapRing(&m, start.back(), segments, Eigen::Vector3d(0, 0, profile_rz_m.back().y()), true);
  return m;
}

TriangleMesh MakePrism(const std::vector<Eigen::Vector2d>& polygon_xy_m, double length_m) {
  SEATWIN_DEMAND(polygon_xy_m.size() >= 3 && length_m > 0);
  TriangleMesh m;
  const int n = static_cast<int>(polygon_xy_m.size());
  for (int k = 0; k < 2; ++k)
    for (const auto& p : polygon_xy_m) AddVertex(&m, Eigen::Vector3d(p.x(), p.y(), k * length_m));
  StitchRings(&m, 0, 2, n, false);
  // convex caps as fans from vertex 0
  for (int j = 1; j + 1 < n; ++j) {
    AddTri(&m, 0, j + 1, j);
    AddTri(&m, n, n + j, n + j + 1);
  }
  return m;
}

TriangleMesh MakeLoft(const std::vector<std::vector<Eigen::Vector3d>>& loops) {
  SEATWIN_DEMAND(loops.size() >= 2 && loops.front().size() >= 3);
  TriangleMesh m;
  const int n = static_cast<int>(loops.front().size());
  for (const auto& loop : loops) {
    SEATWIN_DEMAND(static_cast<int>(loop.size()) == n);
    for (const auto& p : loop) AddVertex(&m, p);
  }
  StitchRings(&m, 0, static_cast<int>(loops.size()), n, false);
  auto centroid = [](const std::vector<Eigen::Vector3d>& l) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : l) c += p;
    return Eigen::Vector3d(c / static_cast<double>(l.size()));
  };
  CapRing(&m, 0, n, centroid(loops.front()), false);
  CapRing(&m, (static_cast<int>(loops.size()) - 1) * n, n, centroid(loops.back()), true);
  return m;
}

TriangleMesh MakeHeightField(double x0_m, double y0_m, double dx_m, double dy_m, int nx, int ny,
                             const std::function<double(double, double)>& depth_m) {
  SEATWIN_DEMAND(nx >= 2 && ny >= 2);
  TriangleMesh m;
  m.vertices.reserve(static_cast<std::size_t>(nx) * ny + 1);
  m.triangles.reserve(2 * static_cast<std::size_t>(nx - 1) * (ny - 1));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = x0_m + i * dx_m, y = y0_m + j * dy_m;
      m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(depth_m(x, y)));
    }
  // x̂ × ŷ = +z (down) in NED, so each cell is wound (i,j) → (i,j+1) → (i+1,j+1) to face up (−z)
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      const int a = i * ny + j, b = (i + 1) * ny + j, c = (i + 1) * ny + j + 1, d = i * ny + j + 1;
      AddTri(&m, a, d, c);
      AddTri(&m, a, c, b);
    }
  return m;
}

void AppendMesh(TriangleMesh* dst, const TriangleMesh& src, const Eigen::Isometry3d& X_DS) {
  const int offset = static_cast<int>(dst->vertices.size());
  dst->vertices.reserve(dst->vertices.size() + src.vertices.size());
  for (const auto& v : src.vertices) dst->vertices.push_back((X_DS * v.cast<double>()).cast<float>());
  dst->triangles.reserve(dst->triangles.size() + src.triangles.size());
  for (const auto& t : src.triangles) dst->triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

Eigen::Isometry3d MakeTransform(const Eigen::Vector3d& p_m, const Eigen::Vector3d& rpy_deg) {
  const double d2r = kPi / 180.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = sim::RotationFromRpy(rpy_deg.x() * d2r, rpy_deg.y() * d2r, rpy_deg.z() * d2r);
  X.translation() = p_m;
  return X;
}

}  // namespace seatwin::scenes
