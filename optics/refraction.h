#pragma once
/// @file
/// Geometric-optics primitives of the laser-line scanner: rays, vector Snell refraction (with total
/// internal reflection as data), specular reflection and ray–plane intersection.
///
/// All quantities are in one frame chosen by the caller (the camera frame C in this module), metres.
/// Directions are unit vectors.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace seatwin::optics {

/// A half-line o + t·d, t ≥ 0, in a frame chosen by the owner.
struct Ray3 {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< metres
  Eigen::Vector3d dir = Eigen::Vector3d::UnitZ();    ///< @pre unit length
  Eigen::Vector3d At(double t) const { return origin + t * dir; }
};

/// An oriented plane {p : n·p = offset}; n is a unit normal.
struct Plane3 {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< @pre unit length
  double offset_m = 0.0;                              ///< n·p for any point p of the plane
  /// Signed distance of p to the plane (positive on the side the normal points to).
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset_m; }
};

/// Result of refracting a direction at an interface.
struct Refraction {
  bool transmitted = false;  ///< false: total internal reflection (`dir` then holds the reflected direction)
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();  ///< unit direction after the interface
  double cos_incidence = 0.0;                     ///< cos θ_i ∈ [0, 1]
  double cos_transmission = 0.0;                  ///< cos θ_t ∈ [0, 1] (0 under TIR)
};

/// Vector form of Snell's law n1·sin θ1 = n2·sin θ2 (docs/physics.md §1.1, Agrawal et al. 2012):
/// t = η·d + (η·cos θ_i − cos θ_t)·m with η = n1/n2, m the normal oriented against d (m·d ≤ 0),
/// cos θ_i = −m·d and cos θ_t = √(1 − η²(1 − cos²θ_i)). A negative radicand is total internal reflection:
/// `transmitted == false` and `dir` is the mirror reflection of d.
/// @param d incident unit direction. @param normal unit interface normal, either orientation.
/// @param n1 index on the incident side, @param n2 index on the far side (both > 0).
Refraction Refract(const Eigen::Vector3d& d, const Eigen::Vector3d& normal, double n1, double n2);

/// Mirror reflection r = d − 2(d·m)m of a direction d on a surface of unit normal m (either orientation).
inline Eigen::Vector3d Reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& m) { return d - 2.0 * d.dot(m) * m; }

/// Ray–plane intersection: the t ≥ t_min_m with ray.At(t) on the plane.
/// @return false when the ray is parallel to the plane (|n·d| < 1e-15) or the hit lies behind t_min_m.
bool IntersectPlane(const Ray3& ray, const Plane3& plane, double* t_m, double t_min_m = 0.0);

/// The point closest to a set of lines (least squares, Σ |(I − d dᵀ)(p − o)|²), e.g. the apex of a bundle
/// of refracted rays extended backwards. @pre at least two non-parallel rays.
Eigen::Vector3d ClosestPointToRays(const Ray3* rays, int count);

/// The shortest distance between two lines (not half-lines), and the parameters of the closest points
/// a.At(t_a), b.At(t_b). For parallel lines t_a = 0 and the distance is that of a.origin to b.
double LineLineDistance(const Ray3& a, const Ray3& b, double* t_a = nullptr, double* t_b = nullptr);

}  // namespace seatwin::optics
