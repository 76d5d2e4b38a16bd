#include "tests/slam/laser_scan_fixtures.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/rng.h"

namespace seatwin::slam::testing {
namespace {

using Eigen::Vector3d;

constexpr double kNone = std::numeric_limits<double>::infinity();

Cylinder Cyl(Vector3d a, Vector3d d, double length_m, double radius_m) {
  return {a, d.normalized(), length_m, radius_m};
}

// the nearest t > 0 of a capped cylinder
double HitCylinder(const Cylinder& c, const Vector3d& o, const Vector3d& u) {
  double best = kNone;
  const Vector3d w = o - c.a;
  const Vector3d up = u - u.dot(c.d) * c.d, wp = w - w.dot(c.d) * c.d;
  const double A = up.squaredNorm(), B = 2.0 * up.dot(wp), C = wp.squaredNorm() - c.radius_m * c.radius_m;
  const double disc = B * B - 4.0 * A * C;
  if (A > 1e-15 && disc >= 0.0) {
    for (const double t : {(-B - std::sqrt(disc)) / (2.0 * A), (-B + std::sqrt(disc)) / (2.0 * A)}) {
      const double s = (w + t * u).dot(c.d);
      if (t > 1e-9 && s >= 0.0 && s <= c.length_m) best = std::min(best, t);
    }
  }
  const double ud = u.dot(c.d);
  if (std::abs(ud) > 1e-12) {
    for (const double s0 : {0.0, c.length_m}) {
      const Vector3d centre = c.a + s0 * c.d;
      const double t = (centre - o).dot(c.d) / ud;
      if (t > 1e-9 && (o + t * u - centre).squaredNorm() <= c.radius_m * c.radius_m) best = std::min(best, t);
    }
  }
  return best;
}

// slab method
double HitBox(const Box& b, const Vector3d& o, const Vector3d& u) {
  double t0 = 0.0, t1 = kNone;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(u(k)) < 1e-15) {
      if (o(k) < b.lo(k) || o(k) > b.hi(k)) return kNone;
      continue;
    }
    double a = (b.lo(k) - o(k)) / u(k), c = (b.hi(k) - o(k)) / u(k);
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return kNone;
  }
  return t0 > 1e-9 ? t0 : kNone;
}

}  // namespace

Structure PipeAndValveStructure() {
  Structure s;
  s.floor_z_m = 5.0;
  const Vector3d x(1, 0, 0), y(0, 1, 0), up(0, 0, -1);
  // two main pipes at different heights, the risers that hold them
  s.cylinders.push_back(Cyl({-1.5, -0.4, 4.2}, x, 3.0, 0.08));
  s.cylinders.push_back(Cyl({-1.2, 0.5, 4.4}, x, 2.4, 0.06));
  s.cylinders.push_back(Cyl({-1.3, -0.4, 5.0}, up, 0.8, 0.08));
  s.cylinders.push_back(Cyl({1.3, -0.4, 5.0}, up, 0.8, 0.08));
  s.cylinders.push_back(Cyl({0.9, 0.5, 5.0}, up, 0.6, 0.06));
  // a branch from the first main pipe with an elbow rising from it
  s.cylinders.push_back(Cyl({0.2, -0.4, 4.2}, y, 0.9, 0.06));
  s.cylinders.push_back(Cyl({0.2, 0.5, 4.2}, up, 0.5, 0.06));
  // valve 1 on the first pipe: body, stem, hand wheel (a thin disc, axis vertical)
  s.boxes.push_back({{-0.62, -0.52, 4.08}, {-0.38, -0.28, 4.32}});
  s.cylinders.push_back(Cyl({-0.5, -0.4, 4.08}, up, 0.22, 0.015));
  s.cylinders.push_back(Cyl({-0.5, -0.4, 3.86}, up, 0.03, 0.12));
  // valve 2 on the second pipe: body, stem, hand wheel (axis along y)
  s.boxes.push_back({{0.5, 0.42, 4.3}, {0.7, 0.58, 4.5}});
  s.cylinders.push_back(Cyl({0.6, 0.58, 4.4}, y, 0.15, 0.015));
  s.cylinders.push_back(Cyl({0.6, 0.73, 4.4}, y, 0.03, 0.1));
  // an anchor block
  s.boxes.push_back({{-1.5, -0.7, 4.8}, {-1.1, -0.1, 5.0}});
  return s;
}

Structure LonePipe(double radius_m, double z_m) {
  Structure s;
  s.floor = false;
  s.cylinders.push_back(Cyl({-15.0, 0.0, z_m}, {1, 0, 0}, 30.0, radius_m));
  return s;
}

double CastRay(const Structure& s, const Vector3d& o, const Vector3d& u, double max_m) {
  double best = kNone;
  for (const Cylinder& c : s.cylinders) best = std::min(best, HitCylinder(c, o, u));
  for (const Box& b : s.boxes) best = std::min(best, HitBox(b, o, u));
  if (s.floor && u.z() > 1e-12) {
    const double t = (s.floor_z_m - o.z()) / u.z();
    if (t > 1e-9) best = std::min(best, t);
  }
  return best <= max_m ? best : -1.0;
}

SimScan ScanStructure(const Structure& s, const sim::PoseVec& X_WS, const ScanPattern& pat, std::uint64_t seed) {
  SimScan out;
  const Eigen::Matrix3d R_WS = sim::RotationFromRpy(X_WS(3), X_WS(4), X_WS(5));
  const Vector3d o_W = X_WS.head<3>();
  const std::uint64_t stream = sim::StreamId("laser_scan_fixture");
  for (int i = 0; i < pat.steps; ++i) {
    const double alpha = -pat.sweep_half_rad + 2.0 * pat.sweep_half_rad * i / std::max(1, pat.steps - 1);
    for (int j = 0; j < pat.columns; ++j) {
      const double beta = -pat.sheet_half_rad + 2.0 * pat.sheet_half_rad * j / std::max(1, pat.columns - 1);
      const Vector3d u_S = (Eigen::AngleAxisd(alpha, Vector3d::UnitY()) * Eigen::AngleAxisd(beta, Vector3d::UnitX()) *
                            Vector3d::UnitZ())
                               .normalized();
      const double r = CastRay(s, o_W, R_WS * u_S, pat.max_range_m);
      if (r < 0.0) continue;
      // the laser model: range noise along the ray, angular noise across it
      const Vector3d e1 = u_S.unitOrthogonal(), e2 = u_S.cross(e1);
      const double sc = r * pat.sigma_across_rad;
      const Eigen::Matrix3d P = pat.sigma_along_m * pat.sigma_along_m * u_S * u_S.transpose() +
                                sc * sc * (Eigen::Matrix3d::Identity() - u_S * u_S.transpose());
      sim::Rng rng(seed, stream, static_cast<std::uint64_t>(i) * 100000u + static_cast<std::uint64_t>(j));
      const double g1 = rng.Normal(), g2 = rng.Normal(), g3 = rng.Normal();
      const Vector3d p_S = r * u_S + pat.sigma_along_m * g1 * u_S + sc * (g2 * e1 + g3 * e2);
      out.cloud_S.Add(p_S, P);
      out.truth_W.push_back(o_W + R_WS * (r * u_S));
      out.step.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return out;
}

sim::PoseVec LookAt(const Vector3d& target, double bearing_rad, double distance_m, double height_m) {
  const Vector3d P = target +
                     Vector3d(distance_m * std::cos(bearing_rad), distance_m * std::sin(bearing_rad), -height_m);
  const Vector3d z = (target - P).normalized();
  const Vector3d x = Vector3d(0, 0, 1).cross(z).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  const Vector3d rpy = sim::RpyFromRotation(R);
  return sim::MakePose(P.x(), P.y(), P.z(), rpy.x(), rpy.y(), rpy.z());
}

}  // namespace seatwin::slam::testing
