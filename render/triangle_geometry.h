#pragma once
/// @file
/// Exact (double-precision) geometry of one triangle for the closest-point queries. All points in one frame
/// (W), metres. Inline: it runs once per candidate triangle.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace seatwin::render {

/// Closest point of triangle (a, b, c) to p (Ericson, "Real-Time Collision Detection", §5.1.5: Voronoi
/// regions of the vertices, edges and face, tested in that order). Degenerate triangles give a point on an
/// edge or vertex.
inline Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  // vertex region a
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  // vertex region b
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  // edge region ab
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  // vertex region c
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  // edge region ac
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  // edge region bc
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  // face region (barycentric v, w)
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) return a;  // fully degenerate (all three points coincide)
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

}  // namespace seatwin::render
