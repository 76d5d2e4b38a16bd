#include "optics/refraction.h"

#include <Eigen/Dense>
#include <cmath>

namespace seatwin::optics {

Refraction Refract(const Eigen::Vector3d& d, const Eigen::Vector3d& normal, double n1, double n2) {
  Refraction out;
  // orient the normal against the incident direction
  double c = -normal.dot(d);
  Eigen::Vector3d m = normal;
  if (c < 0.0) {
    m = -normal;
    c = -c;
  }
  out.cos_incidence = c;
  const double eta = n1 / n2;
  const double k = 1.0 - eta * eta * (1.0 - c * c);
  // negative radicand: total internal reflection, reported as data
  if (k < 0.0) {
    out.transmitted = false;
    out.dir = d + 2.0 * c * m;
    return out;
  }
  const double ct = std::sqrt(k);
  out.transmitted = true;
  out.cos_transmission = ct;
  out.dir = eta * d + (eta * c - ct) * m;
  return out;
}

bool IntersectPlane(const Ray3& ray, const Plane3& plane, double* t_m, double t_min_m) {
  const double den = plane.normal.dot(ray.dir);
  if (std::abs(den) < 1e-15) return false;
  const double t = (plane.offset_m - plane.normal.dot(ray.origin)) / den;
  if (t < t_min_m) return false;
  *t_m = t;
  return true;
}

Eigen::Vector3d ClosestPointToRays(const Ray3* rays, int count) {
  // normal equations Σ (I − d dᵀ) p = Σ (I − d dᵀ) o
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i < count; ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - rays[i].dir * rays[i].dir.transpose();
    A += P;
    b += P * rays[i].origin;
  }
  return A.ldlt().solve(b);
}

double LineLineDistance(const Ray3& a, const Ray3& b, double* t_a, double* t_b) {
  const Eigen::Vector3d w = a.origin - b.origin;
  const double ab = a.dir.dot(b.dir);
  const double da = a.dir.dot(w), db = b.dir.dot(w);
  const double den = 1.0 - ab * ab;
  double ta = 0.0, tb = 0.0;
  // parallel lines: distance of a.origin to b
  if (den < 1e-14) {
    tb = db;
  } else {
    ta = (ab * db - da) / den;
    tb = (db - ab * da) / den;
  }
  if (t_a) *t_a = ta;
  if (t_b) *t_b = tb;
  return (a.At(ta) - b.At(tb)).norm();
}

}  // namespace seatwin::optics
