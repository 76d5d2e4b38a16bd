#include "studies/laser_accuracy_geometry.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "sim/rng.h"

namespace seatwin::studies {

std::optional<Plane3> FitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : points) S += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  // collinear: two vanishing eigenvalues
  if (eig.eigenvalues()(1) <= 1e-18 * std::max(1.0, eig.eigenvalues()(2))) return std::nullopt;
  Plane3 out;
  out.n = eig.eigenvectors().col(0).normalized();
  out.d = out.n.dot(c);
  return out;
}

std::vector<int> PlaneInliers(const Plane3& plane, const std::vector<Eigen::Vector3d>& points, double threshold_m) {
  std::vector<int> in;
  for (size_t i = 0; i < points.size(); ++i)
    if (std::abs(plane.Distance(points[i])) <= threshold_m) in.push_back(static_cast<int>(i));
  return in;
}

namespace {

std::vector<Eigen::Vector3d> Select(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& idx) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(points[i]);
  return out;
}

// the 3-point plane of one RANSAC draw, nullopt when degenerate
std::optional<Plane3> SamplePlane(const std::vector<Eigen::Vector3d>& points, sim::Rng* rng) {
  const auto n = static_cast<std::uint64_t>(points.size());
  const Eigen::Vector3d& a = points[rng->UniformInt(n)];
  const Eigen::Vector3d& b = points[rng->UniformInt(n)];
  const Eigen::Vector3d& c = points[rng->UniformInt(n)];
  const Eigen::Vector3d nrm = (b - a).cross(c - a);
  if (nrm.norm() < 1e-12) return std::nullopt;
  return Plane3{nrm.normalized(), nrm.normalized().dot(a)};
}

}  // namespace

std::optional<Plane3> FitPlaneRansac(const std::vector<Eigen::Vector3d>& points, double threshold_m, int iterations,
                                     std::uint64_t seed) {
  if (points.size() < 3) return std::nullopt;
  std::optional<Plane3> best;
  size_t best_count = 0;
  for (int it = 0; it < iterations; ++it) {
    sim::Rng rng(seed, sim::StreamId("laser_accuracy.ransac"), static_cast<std::uint64_t>(it));
    const std::optional<Plane3> p = SamplePlane(points, &rng);
    if (!p) continue;
    const size_t count = PlaneInliers(*p, points, threshold_m).size();
    if (count > best_count) {
      best_count = count;
      best = p;
    }
  }
  if (!best || best_count < 3) return std::nullopt;
  const std::optional<Plane3> refit = FitPlaneLeastSquares(Select(points, PlaneInliers(*best, points, threshold_m)));
  return refit ? refit : best;
}

std::optional<Line3> IntersectPlanes(const Plane3& a, const Plane3& b) {
  const Eigen::Vector3d dir = a.n.cross(b.n);
  const double s = dir.squaredNorm();
  if (s < 1e-20) return std::nullopt;
  // the point nearest the origin: p = ((d_a n_b − d_b n_a) × ... ) closed form on the span of n_a, n_b
  const Eigen::Vector3d p = (a.d * b.n.cross(dir) + b.d * dir.cross(a.n)) / s;
  return Line3{p, dir.normalized()};
}

std::optional<Eigen::Vector3d> IntersectLinePlane(const Line3& line, const Plane3& plane) {
  const double den = plane.n.dot(line.direction);
  if (std::abs(den) < 1e-15) return std::nullopt;
  return Eigen::Vector3d(line.point + (plane.d - plane.n.dot(line.point)) / den * line.direction);
}

namespace {

// the two face planes of the prism's points: the two largest RANSAC planes, then nearer-plane reassignment
bool FitFaces(const std::vector<Eigen::Vector3d>& pts, const PrismFitOptions& o, Plane3 faces[2],
              std::vector<int> members[2]) {
  const std::optional<Plane3> a = FitPlaneRansac(pts, o.threshold_m, o.iterations, o.seed);
  if (!a) return false;
  std::vector<int> rest;
  for (size_t i = 0; i < pts.size(); ++i)
    if (std::abs(a->Distance(pts[i])) > o.threshold_m) rest.push_back(static_cast<int>(i));
  const std::optional<Plane3> b = FitPlaneRansac(Select(pts, rest), o.threshold_m, o.iterations, o.seed + 1);
  if (!b) return false;
  faces[0] = *a;
  faces[1] = *b;
  for (int round = 0; round <= o.refinements; ++round) {
    members[0].clear();
    members[1].clear();
    for (size_t i = 0; i < pts.size(); ++i) {
      const double da = std::abs(faces[0].Distance(pts[i])), db = std::abs(faces[1].Distance(pts[i]));
      if (std::min(da, db) > o.threshold_m) continue;
      members[da <= db ? 0 : 1].push_back(static_cast<int>(i));
    }
    if (round == o.refinements) break;
    for (int f = 0; f < 2; ++f) {
      const std::optional<Plane3> p = FitPlaneLeastSquares(Select(pts, members[f]));
      if (!p) return false;
      faces[f] = *p;
    }
  }
  return true;
}

double Rms(const Plane3& p, const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& idx) {
  double s = 0.0;
  for (int i : idx) s += p.Distance(pts[i]) * p.Distance(pts[i]);
  return idx.empty() ? 0.0 : std::sqrt(s / static_cast<double>(idx.size()));
}

}  // namespace

PrismMeasurement MeasurePrism(const std::vector<Eigen::Vector3d>& prism_points,
                              const std::vector<Eigen::Vector3d>& base_points, const Eigen::Vector3d& camera,
                              const PrismFitOptions& options) {
  PrismMeasurement out;
  Plane3 faces[2];
  std::vector<int> members[2];
  if (!FitFaces(prism_points, options, faces, members)) return out;
  const std::optional<Plane3> base = FitPlaneRansac(base_points, options.threshold_m, options.iterations, options.seed);
  if (!base) return out;
  // (P1): normals towards the camera
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int f = 0; f < 2; ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : members[f]) c += prism_points[i];
    c /= std::max<size_t>(1, members[f].size());
    centroid += 0.5 * c;
    if (faces[f].n.dot(camera - c) < 0.0) faces[f] = {-faces[f].n, -faces[f].d};
  }
  const double between = std::acos(std::clamp(faces[0].n.dot(faces[1].n), -1.0, 1.0));
  out.apex_angle_deg = 180.0 - between * 180.0 / std::numbers::pi;
  // (P2), (P3)
  const std::optional<Line3> ridge = IntersectPlanes(faces[0], faces[1]);
  const std::optional<Line3> ea = IntersectPlanes(faces[0], *base), eb = IntersectPlanes(faces[1], *base);
  if (!ridge || !ea || !eb) return out;
  const Plane3 section{ridge->direction, ridge->direction.dot(centroid)};
  const std::optional<Eigen::Vector3d> qa = IntersectLinePlane(*ea, section), qb = IntersectLinePlane(*eb, section);
  if (!qa || !qb) return out;
  out.edge_m = (*qa - *qb).norm();
  out.base_points = static_cast<int>(PlaneInliers(*base, base_points, options.threshold_m).size());
  for (int f = 0; f < 2; ++f) {
    out.face_points[f] = static_cast<int>(members[f].size());
    out.face_rms_m[f] = Rms(faces[f], prism_points, members[f]);
  }
  out.valid = true;
  return out;
}

Flatness MeasureFlatness(const std::vector<Eigen::Vector3d>& points) {
  Flatness out;
  const std::optional<Plane3> p = FitPlaneLeastSquares(points);
  if (!p) return out;
  out.plane = *p;
  out.points = static_cast<int>(points.size());
  double s1 = 0.0, s2 = 0.0;
  for (const auto& q : points) {
    const double d = std::abs(p->Distance(q));
    s1 += d;
    s2 += d * d;
    out.max_abs_m = std::max(out.max_abs_m, d);
  }
  out.mean_abs_m = s1 / out.points;
  out.rms_m = std::sqrt(s2 / out.points);
  out.valid = true;
  return out;
}

namespace {
// the face's side (of its two principal directions in the plane) the stripes advance along: the one the
// regression of the points on their mirror step leans to
Eigen::Vector3d GaugeAxis(const std::vector<Eigen::Vector3d>& face, const std::vector<int>& step) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double step_mean = 0.0;
  for (std::size_t i = 0; i < face.size(); ++i) {
    c += face[i];
    step_mean += step[i];
  }
  c /= static_cast<double>(face.size());
  step_mean /= static_cast<double>(face.size());
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < face.size(); ++i) {
    g += (step[i] - step_mean) * (face[i] - c);
    S += (face[i] - c) * (face[i] - c).transpose();
  }
  const Eigen::Matrix3d E = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors();
  return std::abs(E.col(2).dot(g)) >= std::abs(E.col(1).dot(g)) ? E.col(2) : E.col(1);
}
}  // namespace

GaugeMeasurement MeasureGauge(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& steps,
                              const PrismFitOptions& options) {
  GaugeMeasurement out;
  const std::optional<Plane3> top = FitPlaneRansac(points, options.threshold_m, options.iterations, options.seed);
  if (!top) return out;
  std::vector<Eigen::Vector3d> face;
  std::vector<int> face_steps;
  for (int i : PlaneInliers(*top, points, options.threshold_m)) {
    face.push_back(points[i]);
    face_steps.push_back(steps[i]);
  }
  if (face.size() < 3) return out;
  const Eigen::Vector3d a = GaugeAxis(face, face_steps);
  // each stripe's mean position along a (its points' noise and mixed edge pixels averaged)
  std::map<int, std::pair<double, int>> stripe;
  for (std::size_t i = 0; i < face.size(); ++i) {
    auto& [sum, count] = stripe[face_steps[i]];
    sum += a.dot(face[i]);
    ++count;
  }
  double lo = 1e300, hi = -1e300;
  int n = 0;
  for (const auto& [step, sc] : stripe) {
    if (sc.second < 3) continue;
    lo = std::min(lo, sc.first / sc.second);
    hi = std::max(hi, sc.first / sc.second);
    ++n;
  }
  if (n < 3) return out;
  out.length_m = (hi - lo) * n / (n - 1.0);  // (G1)
  out.face_points = static_cast<int>(face.size());
  out.stripes = n;
  out.valid = true;
  return out;
}

}  // namespace seatwin::studies
