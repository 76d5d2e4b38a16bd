#pragma once
/// @file
/// Cones across mirror steps (beyond the thesis, issue 20): the elliptical-cone parameters of every step as
/// smooth functions of the mirror step, fitted once to the sheets of a few knot steps, so a full scan
/// (2751 steps) needs no per-step fit (CalibrateStep: ≈ 7 ms each, ≈ 19 s per scan).
///
/// Parameterisation (frames: C the camera frame, Q the cone frame, metres, radians). With the reference
/// frame R0 = [x0 y0 z0]: z0 = the laser-port normal n, x0 = y_C made orthogonal to n (the direction the fan
/// spreads along, the mirror axis), y0 = z0 × x0, the cone of step s is
///   X_CQ(s) = [R0·Exp(w(s)) | apex(s)],  G(q) = b(s)²·q_x²/a(s)² + q_y² − b(s)²·q_z² = 0  (q = p_Q),
/// i.e. Palomer's cone x²/a² + y²/b² = z² (sheet_surfaces.h) multiplied by b², with b *signed*: the fan is
/// always at β ≈ +90° (q_y = b·h·sin β), and the sheet passes smoothly through the planar step (γ = 0,
/// b = 0: G = q_y², the plane q_y = 0). Each of the ten functions p_i(s) ∈ {apex (3), w (3), log a, b,
/// β_lo, β_hi} (β in the b > 0 convention: cos β = q_x/(a·q_z)) is a Chebyshev series of degree D in the
/// normalised step t = (2s − s0 − s1)/(s1 − s0) ∈ [−1, 1]:
///   p_i(s) = Σ_{j=0..D} c_ij·T_j(t),  T_0 = 1, T_1 = t, T_{j+1} = 2t·T_j − T_{j−1}.                 (F1)
/// The fit (FitConeFamily): (F2) per knot step, the physics start: the centred conic A·u² + B·uv + C·v² = 1
/// of the directions u = d_x/d_z, v = d_y/d_z in R0 (exact for the directions: docs/laser.md §3), its
/// principal axes giving w = (0, 0, their turn about the port normal) and (1/a², 1/b²), sign b = sign of the
/// mean v along y_Q, apex = the point closest to the rays; (F3) Chebyshev
/// least squares of each parameter over the knots; (F4) Ceres LM on all knots' Sampson distances
/// G/|∇G| over the 8·(D+1) shape coefficients jointly; (F5) the fan extent of each knot, fitted alike.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "optics/laser_projector.h"
#include "optics/laser_scanner_config.h"
#include "optics/sheet_surfaces.h"
#include "optics/triangulation.h"

namespace seatwin::optics {

/// Options of the family fit.
struct ConeFamilyOptions {
  int degree = 8;  ///< D, Chebyshev degree of every parameter
  int knots = 41;  ///< knot steps, Chebyshev–Lobatto spaced over [s0, s1] (≥ D + 1)
  SheetSampling sampling{.rays = 35, .points_per_ray = 6, .first_m = 0.2, .spacing_m = 0.25};
  int max_iterations = 300;       ///< LM iterations of the joint refinement (F4)
  double margin_fraction = 0.02;  ///< the β extent widened by this fraction of its span per side
};

/// The fitted family: coefficients c_ij of (F1), row i = parameter, column j = degree.
struct ConeFamily {
  double step_begin = 0.0, step_end = 1.0;  ///< s0 < s1, the steps it was fitted over
  Eigen::Matrix3d R0_CQ = Eigen::Matrix3d::Identity();
  Eigen::MatrixXd coefficients;  ///< 10 × (D + 1): apex x, y, z; w x, y, z; log a; b; β_lo; β_hi
  double margin_fraction = 0.02;
  // fit diagnostics, over the knots' samples
  double rms_m = 0.0, max_m = 0.0;  ///< Sampson distances after (F4)
  int iterations = 0;
  bool converged = false;
  std::string message;
};

/// The reference frame R0 of (F1) from the laser-port normal n_C (unit).
Eigen::Matrix3d ConeFamilyFrame(const Eigen::Vector3d& n_C);

/// The ten parameter values p(s) of (F1).
Eigen::Matrix<double, 10, 1> ConeFamilyParameters(const ConeFamily& family, double step);

/// The cone of step s in sheet_surfaces.h's form (b ≥ 0: a negative b flips the extent to [−β_hi, −β_lo]),
/// and the sheet's planar limit (the plane q_y = 0 through the apex) for |b| < 1e-12.
/// @return false when the step is planar (then only *plane is set).
bool ConeFamilyCone(const ConeFamily& family, double step, EllipticalCone* cone, Plane3* plane);

/// The triangulation model of one step from the family (no fit): mirror, cone (or the planar limit as
/// fit.plane with fit.cone_valid = false), the kernel with the extent margin. fit.plane is always the limit
/// plane (a stand-in: the family has no per-step plane fit).
StepSheet ConeFamilySheet(const ConeFamily& family, const LaserProjector& projector, double step);

/// ConeFamilySheet for steps s0, s0 + stride, …, ≤ s1 (a whole scan).
std::vector<StepSheet> ConeFamilySheets(const ConeFamily& family, const LaserProjector& projector, int step_begin,
                                        int step_end, int stride = 1);

/// Fits the family to the projector's exact rays over the steps [step_begin, step_end] (F2–F5).
/// @pre step_end > step_begin, options.knots ≥ options.degree + 1 ≥ 2.
ConeFamily FitConeFamily(const LaserProjector& projector, double step_begin, double step_end,
                         const ConeFamilyOptions& options = {});

/// The family's extra triangulation error against per-step cones (issue 20's check: ≤ 0.01 mm mean): on each
/// of `steps`, points on the projector's exact rays (13 fan angles from 3 % to 97 % of the fan, 0.3, 0.6, 0.9 and
/// 1.2 m into the water), each seen along the ray from 0.4 m before it towards the camera centre, triangulated
/// by the family's sheet and by the step's own fitted cone (CalibrateStep with `sampling`); millimetres.
struct ConeFamilyError {
  double family_mean_mm = 0.0, per_step_mean_mm = 0.0, extra_mm = 0.0, family_worst_mm = 0.0;
  int points = 0, family_lost = 0;  ///< compared points; points the family's sheet missed
};
ConeFamilyError ConeFamilyExtraError(const ConeFamily& family, const LaserProjector& projector,
                                     const std::vector<double>& steps, const SheetSampling& sampling);

/// The family as a scanner description holds it (its coefficients, not its fit diagnostics), and back:
/// FromConeFamilyConfig(ToConeFamilyConfig(f), n) gives the same sheets as f when n is the port normal f was
/// fitted with. @pre config passed LaserScannerConfig::Validate.
ConeFamilyConfig ToConeFamilyConfig(const ConeFamily& family);
ConeFamily FromConeFamilyConfig(const ConeFamilyConfig& config, const Eigen::Vector3d& laser_port_normal_C);

}  // namespace seatwin::optics
