#pragma once
/// @file
/// Surfaces that model the refracted laser sheet of one mirror step: the state-of-the-art plane and
/// Palomer's elliptical cone (Ch.3; Ch.6 §4.1.5 Eq (1)–(2); appendix A), their ray intersections and their
/// fits to points sampled along the modelled rays.
///
/// Cone, in its own frame Q: c(h, β) = [a·h·cos β, b·h·sin β, h], h > 0 (the nappe the light is on), i.e.
/// x²/a² + y²/b² = z², z > 0; placed in the sensor frame C by X_CQ (the thesis's W_t_Q, Eq (2)). Behind a
/// flat port the directions of the refracted fan lie exactly on such a cone whose axis is the port normal
/// (docs/laser.md derives a = n_a/√(n_w² − n_a²)-type half-widths); only the non-concurrency of the rays
/// (the port's thickness and offset) makes it an approximation. The fan occupies β ∈ [β0, β1].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "optics/refraction.h"

namespace seatwin::optics {

/// An elliptical cone with its fan extent.
struct EllipticalCone {
  Eigen::Isometry3d X_CQ = Eigen::Isometry3d::Identity();  ///< apex = translation, axis = z column
  double a = 1.0;                                          ///< half-width slope along x_Q (> 0)
  double b = 1.0;                                          ///< half-width slope along y_Q (> 0)
  double beta_begin_rad = -3.14159265358979323846;         ///< fan extent, β = atan2(y/b, x/a)
  double beta_end_rad = 3.14159265358979323846;            ///< β_end > β_begin, span ≤ 2π
};

/// Precomputed form of a cone for fast intersection (the hot path of the triangulation).
struct ConeKernel {
  Eigen::Matrix3d R_QC;
  Eigen::Vector3d p_QC;  ///< C's origin in Q
  double inv_a2 = 1.0, inv_b2 = 1.0, inv_a = 1.0, inv_b = 1.0;
  double c0x = 1.0, c0y = 0.0, c1x = 1.0, c1y = 0.0;  ///< unit (cos, sin) of the extent limits
  bool wide = true;                                   ///< extent spans ≥ π
  Eigen::Isometry3d X_CQ;
};

/// Builds the kernel; `margin_rad` widens the extent on both sides.
ConeKernel MakeConeKernel(const EllipticalCone& cone, double margin_rad = 0.0);

/// One ray–surface intersection.
struct SurfaceHit {
  bool valid = false;
  double lambda_m = 0.0;  ///< along the ray
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// Closed-form ray–cone intersection (appendix A, Eq (A.18)) in a cancellation-free form:
/// with the ray o + λv in Q, A = v_x²/a² + v_y²/b² − v_z², B = 2(o_x v_x/a² + o_y v_y/b² − o_z v_z),
/// C = o_x²/a² + o_y²/b² − o_z²; q = −½(B + sgn(B)√(B² − 4AC)), λ ∈ {q/A, C/q} (linear when A ≈ 0).
/// Keeps the nearest λ > 0 whose point is on the h > 0 nappe and inside the fan's β extent.
SurfaceHit IntersectCone(const ConeKernel& cone, const Ray3& ray_C);

/// Ray–plane intersection (λ > 0).
SurfaceHit IntersectSheetPlane(const Plane3& plane, const Ray3& ray_C);

/// First-order geometric (Sampson) distance of p_C to the cone surface: F/|∇F|, F = x²/a² + y²/b² − z².
double ConeDistance(const EllipticalCone& cone, const Eigen::Vector3d& p_C);

/// Exact orthogonal distance of p_C to the cone surface (both nappes' h ≥ 0 half, apex included): the
/// cone is the union of the generatrices h·ĝ(β), ĝ ∝ (a cos β, b sin β, 1), h ≥ 0, so the distance is
/// min_β |q − max(0, q·ĝ)ĝ|, found by a 256-point scan of β and golden-section refinement (1e-13 rad).
/// Unsigned, metres. Slow (≈ 400 evaluations); for studies and tests, not for triangulation.
double ConeGeometricDistance(const EllipticalCone& cone, const Eigen::Vector3d& p_C);

/// Result of fitting a plane and a cone to one step's sample points.
struct SheetFit {
  Plane3 plane;
  double plane_rms_m = 0.0, plane_max_m = 0.0;
  EllipticalCone cone;
  bool cone_valid = false;  ///< false: degenerate (planar sheet, in air) or the solver failed
  double cone_rms_m = 0.0, cone_max_m = 0.0;
  double cone_cost_m2 = 0.0;  ///< final Ceres cost ½Σ r² (the thesis's Fig 7.7 quantity)
  int cone_iterations = 0;
  bool cone_converged = false;  ///< Ceres stopped on a tolerance (not on max_iterations)
  std::string message;          ///< solver report or the reason the cone is not valid
};

/// Options of the fit.
struct SheetFitOptions {
  Eigen::Vector3d axis_hint = Eigen::Vector3d::UnitZ();  ///< initial cone axis (the laser port normal)
  double planar_tolerance_m = 1e-10;                     ///< plane max error below this: the sheet is planar, no cone
  /// LM iterations. The cost valley is very flat (a, b, the axis tilt and the apex along the axis trade
  /// off): 100 iterations leave the cost within ≈ 1 % and the worst distance within ≈ 0.5 % of the
  /// converged fit, which needs 650–1100 (docs/laser.md §3); the study uses 5000.
  int max_iterations = 100;
};

/// Fits the total-least-squares plane (exact PCA minimiser of Σ orthogonal distance²) and the elliptical
/// cone (Ceres Levenberg–Marquardt on the Sampson distance over apex, orientation, log a, log b; apex
/// initialised at the point closest to the rays, axis at `axis_hint`, (a, b, in-plane rotation) from a
/// conic fit of the directions) to `points_C`, which were sampled along `rays_C` (Ch.6 §4.1.5).
/// @pre points_C.size() ≥ 8, rays_C.size() ≥ 3.
SheetFit FitSheet(const std::vector<Eigen::Vector3d>& points_C, const std::vector<Ray3>& rays_C,
                  const SheetFitOptions& options = {});

}  // namespace seatwin::optics
