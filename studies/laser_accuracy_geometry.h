#pragma once
/// @file
/// The measurements of the laser scanner's accuracy experiments (Palomer Ch.6 §5.1, Ch.7 §7.2.1), made
/// automatically on a triangulated cloud: least-squares and RANSAC planes, their intersection lines, the
/// prism's 64° angle and 200 mm edge, and a flat wall's distances to its best-fit plane.
///
/// Frame: whatever frame the points are in (the studies use the camera frame C), metres; angles in degrees
/// where the name says so.
///
/// Prism (scenes/tank.h: base angles 58°, apex 64°, base edge 200 mm, standing on its base): the two sloped
/// faces A, B (the apex between them) and the base plane F it stands on (the floor or wall behind it):
///     apex angle   θ = 180° − ∠(n_A, n_B),  n_A, n_B oriented towards the camera (both faces seen)   (P1)
///     ridge        R = A ∩ B;  base edges  E_A = A ∩ F,  E_B = B ∩ F                                  (P2)
///     edge length  ℓ = |E_A(Σ) − E_B(Σ)|,  Σ the plane through the face points' centroid ⊥ R        (P3)
/// ℓ is the thesis's 200 mm: the side of the cross-section opposite the 64° apex, between the two base
/// edges (the thesis picks its two ends by hand, Ch.6 §5.1); (P3) measures it where the faces were scanned.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace seatwin::studies {

/// The plane n·p = d, |n| = 1.
struct Plane3 {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double Distance(const Eigen::Vector3d& p) const { return n.dot(p) - d; }  ///< signed
};

/// The total-least-squares plane of ≥ 3 points (the smallest principal axis of their scatter about the
/// centroid). @return nullopt for fewer than 3 points or collinear ones.
std::optional<Plane3> FitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points);

/// The indices of `points` within `threshold_m` of `plane`.
std::vector<int> PlaneInliers(const Plane3& plane, const std::vector<Eigen::Vector3d>& points, double threshold_m);

/// RANSAC: `iterations` planes through 3 points drawn from Rng(seed, StreamId("laser_accuracy.ransac"),
/// iteration) among `points`; the one with the most inliers within `threshold_m`, refitted by least squares on
/// its inliers. @return nullopt when no plane has 3 inliers.
std::optional<Plane3> FitPlaneRansac(const std::vector<Eigen::Vector3d>& points, double threshold_m, int iterations,
                                     std::uint64_t seed);

/// A line p(t) = point + t·direction, |direction| = 1.
struct Line3 {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
};

/// The intersection line of two planes (its point the one nearest the origin). nullopt when parallel.
std::optional<Line3> IntersectPlanes(const Plane3& a, const Plane3& b);

/// Where `line` crosses `plane`. nullopt when parallel.
std::optional<Eigen::Vector3d> IntersectLinePlane(const Line3& line, const Plane3& plane);

/// The prism measured by (P1)–(P3).
struct PrismMeasurement {
  bool valid = false;
  double apex_angle_deg = 0.0;  ///< θ of (P1)
  double edge_m = 0.0;          ///< ℓ of (P3)
  int face_points[2] = {0, 0};  ///< points assigned to A and B
  int base_points = 0;          ///< inliers of F
  double face_rms_m[2] = {0.0, 0.0};
};

/// How the faces are found.
struct PrismFitOptions {
  double threshold_m = 0.002;  ///< RANSAC inlier distance
  int iterations = 400;
  int refinements = 3;  ///< reassign every point to its nearer face plane (within threshold), refit
  std::uint64_t seed = 1;
};

/// Measures the prism from its points (`prism_points`: the object's, as the thesis selects them by hand)
/// and the base plane's (`base_points`). The faces A, B: the largest RANSAC plane of the prism's points, then
/// the largest of the rest; then `refinements` rounds of assigning each point to its nearer plane and
/// refitting both (points near the ridge are within the threshold of both: the nearer plane is theirs).
/// `camera` (same frame) orients the normals for (P1). Invalid when a plane cannot be found.
PrismMeasurement MeasurePrism(const std::vector<Eigen::Vector3d>& prism_points,
                              const std::vector<Eigen::Vector3d>& base_points, const Eigen::Vector3d& camera,
                              const PrismFitOptions& options = {});

/// A flat surface's points against their least-squares plane (Ch.7 §7.2.1).
struct Flatness {
  bool valid = false;
  int points = 0;
  double mean_abs_m = 0.0, rms_m = 0.0, max_abs_m = 0.0;
  Plane3 plane;
};
Flatness MeasureFlatness(const std::vector<Eigen::Vector3d>& points);

/// A gauge block's length from the points of its top face (Ch.7 §7.2.1: the thesis picks its two ends by
/// hand). The face: the largest RANSAC plane of the block's points; its axis a: of the face's two principal
/// directions, the one the stripes advance along (the regression of the points on their mirror step leans to
/// it; the block lies across the stripes, as the experiment places it). Its n stripes (mirror steps with
/// ≥ 3 face points) sample it every s ≈ extent/(n − 1), each stripe placed at the mean a·p of its points, and
/// each end is missed by U(0, s):
///     ℓ = (max − min over the stripes of their mean a·p) · n/(n − 1)                                   (G1)
/// (E[extent] = ℓ − s). Invalid for fewer than 3 stripes on the face.
struct GaugeMeasurement {
  bool valid = false;
  double length_m = 0.0;
  int face_points = 0, stripes = 0;
};
GaugeMeasurement MeasureGauge(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& steps,
                              const PrismFitOptions& options = {});

}  // namespace seatwin::studies
