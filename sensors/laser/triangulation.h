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

#include "sensors/laser/laser_projector.h"
#include "sensors/laser/sheet_surfaces.h"

namespace seatwin::sensors::laser {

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
  double alpha_rad = 0.0;                         ///< ray model only
  double miss_m = 0.0;                            ///< ray model only: remaining ray–ray distance
  int evaluations = 0;                            ///< ray model only: laser traces used
};

/// Ray model. @param tolerance_rad bracket width at which the search stops.
Triangulation TriangulateRayModel(const LaserProjector& projector, const MirrorAtStep& mirror, const Ray3& camera_ray,
                                  double tolerance_rad = 1e-9);

/// Cone model (falls back to the plane when the step's sheet is planar: then the plane is exact).
Triangulation TriangulateCone(const StepSheet& sheet, const Ray3& camera_ray);

/// Plane model.
Triangulation TriangulatePlane(const StepSheet& sheet, const Ray3& camera_ray);

}  // namespace seatwin::sensors::laser
