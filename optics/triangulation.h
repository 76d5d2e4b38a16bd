#pragma once
/// @file
/// Triangulation of a laser-lit pixel: its camera water ray r_u,2 against the laser light of the mirror
/// step that lit it (Palomer Ch.4 §3.1, Ch.6 §4.1.4–4.1.5), by three models:
///  - ray model: the α whose laser ray r_α,3 meets r_u,2, found by 1-D minimisation of the ray–ray
///    distance over the fan [α0, α1] (Brent's bracketed method on the signed distance, whose zero is the
///    minimum of the distance), to 1e-9 rad;
///  - elliptical cone fitted per step (closed form, appendix A);
///  - plane fitted per step (the state of the art).
/// All in the camera frame C, metres.

#include <Eigen/Core>
#include <vector>

#include "optics/laser_projector.h"
#include "optics/sheet_surfaces.h"

namespace seatwin::optics {

/// How a step's sheet is sampled for the fit (Ch.6 §4.1.5, Ch.7 §7.2.1: 35 rays, 5 points every 100 mm
/// starting 100 mm beyond the outer port interface).
struct SheetSampling {
  int rays = 35;
  int points_per_ray = 5;
  double first_m = 0.1;
  double spacing_m = 0.1;
};

/// The calibrated light model of one mirror step.
struct StepSheet {
  double step = 0.0;
  MirrorAtStep mirror;
  SheetFit fit;
  ConeKernel cone;  ///< valid when fit.cone_valid
};

/// The modelled rays of a step and the points sampled along them.
struct SheetSamples {
  std::vector<Ray3> rays;
  std::vector<Eigen::Vector3d> points;
  int invalid_rays = 0;  ///< rays lost to total internal reflection or missing the mirror/port
};

/// Traces `sampling.rays` fan rays evenly over [α0, α1] at `step` and samples points along them.
SheetSamples SampleSheet(const LaserProjector& projector, double step, const SheetSampling& sampling);

/// Samples and fits the plane and the cone of one step (axis hint: the laser port normal).
StepSheet CalibrateStep(const LaserProjector& projector, double step, const SheetSampling& sampling);

/// One triangulated point.
struct Triangulation {
  bool valid = false;
  Eigen::Vector3d p_C = Eigen::Vector3d::Zero();  ///< on the camera ray
  double alpha_rad = 0.0;                         ///< ray models only
  double miss_m = 0.0;                            ///< ray model only: remaining ray–ray distance
  int evaluations = 0;  ///< ray models only: laser rays evaluated (traces; for TriangulateExactFast the inverse first)
};

/// Ray model. @param tolerance_rad bracket width at which the search stops.
Triangulation TriangulateRayModel(const LaserProjector& projector, const MirrorAtStep& mirror, const Ray3& camera_ray,
                                  double tolerance_rad = 1e-9);

/// The ray model's per-step bracket: the fan's end rays [α0, α1] traced once per step (they do not depend on
/// the pixel), for the warm-started baseline.
struct RayModelBracket {
  MirrorAtStep mirror;
  double alpha_lo_rad = 0.0, alpha_hi_rad = 0.0;
  Ray3 laser_lo, laser_hi;  ///< r_α,3 at α0 and α1
  bool valid = false;       ///< false: an end ray misses the mirror or the port
};

/// Traces the bracket ends of one step.
RayModelBracket MakeRayModelBracket(const LaserProjector& projector, const MirrorAtStep& mirror);

/// The ray model warm-started from a neighbouring pixel of the same step (the benchmark's strong baseline):
/// the same Brent root of the signed ray–ray distance and the same stopping rule (bracket below
/// `tolerance_rad`) as TriangulateRayModel, but the bracket ends come from `bracket` (no trace) and the search
/// starts from the two points α_g = `alpha_guess_rad` and α_g + `probe_rad` (e.g. the neighbour's α and the
/// last α increment along the stripe): Brent runs on the narrowest of [α0, α1] ∩ {α_g, α_g + probe} that
/// brackets the sign change. The laser ray of the root is the last one traced (no re-trace).
/// A non-finite guess starts from the bracket alone. Same answers as the cold search within its tolerance.
Triangulation TriangulateRayModelWarm(const LaserProjector& projector, const RayModelBracket& bracket,
                                      const Ray3& camera_ray, double alpha_guess_rad, double probe_rad,
                                      double tolerance_rad = 1e-9);

/// The fan angle α of the laser ray through the point p_C (LaserProjector::RayThrough; exact when p_C is on
/// the ray model's sheet). @return NaN if p_C is not beyond the laser port.
double FanAngleThrough(const LaserProjector& projector, const MirrorAtStep& mirror, const Eigen::Vector3d& p_C);

/// Exact triangulation at near-cone speed (beyond the thesis): α₀ from the cone's intersection
/// (LaserProjector::RayThrough, which also gives that α's exact water ray and its derivative without a
/// forward trace), then Newton steps on the ray model's signed distance f(α) with its exact derivative
/// (each further step one LaserProjector::TraceWithDerivative), until a step falls below 1e-4 rad (quadratic
/// convergence: the next iterate's error is then ≈ |f''/2f'|·1e-8 rad); the point is the camera-ray
/// parameter t(α) of the closest point carried to the root to first order, t + t'·Δα (error ½t''Δα²).
/// At most 4 steps; invalid when the cone misses or the steps do not settle.
Triangulation TriangulateExactFast(const LaserProjector& projector, const StepSheet& sheet, const Ray3& camera_ray);

/// Cone model (falls back to the plane when the step's sheet is planar: then the plane is exact).
Triangulation TriangulateCone(const StepSheet& sheet, const Ray3& camera_ray);

/// Plane model.
Triangulation TriangulatePlane(const StepSheet& sheet, const Ray3& camera_ray);

}  // namespace seatwin::optics
