#pragma once
/// @file
/// The cone-limit study of Palomer Ch.7 §7.2.1 (Figs 7.5–7.7) and its extension, on the exact ray model
/// of a scanner config: (a) plane vs cone fit error against the laser–viewport incidence, (b) the curved
/// projection of a very wide fan on a plane, (c) cone-fit cost against aperture, (d) the errors against
/// viewport thickness, glass index and water index. Pure computation; `seatwin cone-study` (cone_study_files.h) writes
/// files.
///
/// Incidence γ: the angle between the laser sheet in air (after the mirror) and the laser-port normal;
/// γ = 0 when the sheet contains the normal (then the refracted sheet is exactly planar). A step with the
/// requested γ is found by a secant solve on the mirror step.
///
/// Why the cone is not exact (docs/laser.md §3): the refracted directions lie exactly on an elliptical
/// cone about the port normal n, and every refracted ray, extended back, crosses the line ℓ = {S + z·n}
/// through the virtual source S (the laser origin mirrored in the mirror), because each ray stays in its
/// plane of incidence, which contains ℓ. The rays cross ℓ at different z (spread Δz ∝ the source-to-port
/// distance D), so they are not concurrent and no cone holds them all; the residual is measured here as
/// worst ≈ κ·Δz·sin γ (κ = 0.065 over (a), 0.05–0.07 over (d)): it grows linearly with the incidence. This law
/// replaces the thesis's "the cone error does not grow with incidence" as the expected behaviour (issue 20);
/// one κ is fitted over (a) (FitLawCoefficient). Each fit also reports a control: the same directions from one
/// common point, which the cone fits to rounding. All worst errors are those of least-squares fits (the cone
/// minimises Σ Sampson², the plane Σ distance²), not of minimax fits, whose worst error would be lower.

#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/triangulation.h"

namespace seatwin::studies {

using optics::LaserProjector;
using optics::LaserScannerConfig;
using optics::SheetSampling;

/// Signed incidence γ (rad) of the sheet at a (fractional) mirror step.
double SheetIncidence(const LaserProjector& projector, double step);

/// The step whose sheet has incidence γ (secant iterations to 1e-12 rad).
double StepForIncidence(const LaserProjector& projector, double gamma_rad);

/// Options; defaults are the thesis's numbers.
struct ConeStudyOptions {
  // (a)
  int a_rays = 35;
  double a_aperture_deg = 55.0;
  double a_gamma_max_deg = 22.0;
  double a_gamma_step_deg = 1.0;
  SheetSampling a_sampling{.rays = 35, .points_per_ray = 5, .first_m = 0.1, .spacing_m = 0.1};
  // (b)
  int b_rays = 171;
  double b_aperture_deg = 175.0;
  double b_gamma_min_deg = -20.0, b_gamma_max_deg = 20.0;
  int b_gamma_count = 9;
  double b_plane_distance_m = 0.5;  ///< from the outer viewport interface
  // (c)
  double c_gamma_deg = 20.0;
  double c_aperture_min_deg = 10.0, c_aperture_max_deg = 175.0, c_aperture_step_deg = 5.0;
  // (d)
  std::vector<double> d_thickness_m{0.002, 0.005, 0.01, 0.02, 0.04};
  std::vector<double> d_glass_index{1.0003, 1.49, 1.52, 1.77};
  std::vector<double> d_water_index{1.33, 1.34, 1.35};
  std::vector<double> d_port_gap_m{0.005, 0.03, 0.06, 0.1, 0.2};  ///< mirror axis → inner port interface
  double d_gamma_deg = 20.0;
  int fit_max_iterations = 5000;  ///< converged fits (the calibration default of 100 is within ≈ 1 %)
  double law_fit_gamma_min_deg = 1.0, law_fit_gamma_max_deg = 22.0;  ///< the (a) points κ is fitted over
};

/// One fit of the study.
struct StudyFit {
  double gamma_deg = 0.0;
  double aperture_deg = 0.0;
  double parameter = 0.0;  ///< (d): the varied value
  double plane_worst_mm = 0.0, plane_rms_mm = 0.0;
  double cone_worst_mm = 0.0;          ///< worst exact orthogonal distance (ConeGeometricDistance)
  double cone_rms_mm = 0.0;            ///< of the Sampson distances the fit minimises
  double cone_sampson_worst_mm = 0.0;  ///< worst Sampson distance (agrees with the exact one to ≈ 0.05 %)
  double cone_cost_mm2 = 0.0;          ///< final cost ½Σ r² of the cone fit
  bool cone_degenerate = false;        ///< planar sheet: the cone's limit is the plane (its errors are reported)
  bool cone_converged = false;         ///< Ceres stopped on its tolerances
  int cone_iterations = 0;
  double concurrent_cone_worst_mm = 0.0;  ///< control: the same directions from one point, fitted alike
  double source_to_port_m = 0.0;          ///< D: virtual source S to the inner port interface, along n
  double apex_spread_mm = 0.0;            ///< Δz: spread of the rays' crossings of ℓ = {S + z·n}
  double line_miss_max_m = 0.0;           ///< largest distance of a ray to ℓ (0 up to rounding: the rays do cross it)
  double law_coefficient = 0.0;           ///< κ = cone_worst / (Δz·sin γ) (0 at γ = 0)
  int rays = 0;
};

/// One projected point of (b).
struct StudyProjection {
  double gamma_deg = 0.0, alpha_deg = 0.0;
  double u_m = 0.0, v_m = 0.0;  ///< on the projection plane: u across the fan's normal plane, v along y_C
  bool valid = false;           ///< false: lost (total internal reflection or missing the plane)
};

/// All results.
struct ConeStudy {
  std::vector<StudyFit> a;
  std::vector<StudyProjection> b;
  std::vector<StudyFit> c;
  double c_knee_aperture_deg = 0.0;      ///< largest distance below the chord of the normalised cost curve
  double c_steepest_aperture_deg = 0.0;  ///< aperture where the cost's slope is largest
  std::vector<StudyFit> d_thickness, d_glass, d_water, d_port_gap;
  double a_cone_slope_mm_per_deg = 0.0;  ///< least-squares slope of the cone's worst error over γ ≥ 5°
  double a_cone_growth_ratio = 0.0;      ///< cone worst at the largest γ over cone worst at 5°
  double law_coefficient_min = 0.0, law_coefficient_max = 0.0;  ///< κ over (a) and (d), γ > 0
  double law_coefficient_fit = 0.0;         ///< κ fitted over (a) within the options' γ range (FitLawCoefficient)
  double law_fit_worst_rel_residual = 0.0;  ///< max |worst − κ·Δz·sin γ| / worst over those points
  int law_fit_points = 0;
  std::string geometry;  ///< a one-paragraph description of the geometry used
};

/// The least-squares κ of worst = κ·x, x = Δz·sin γ (apex_spread_mm · sin gamma_deg), over the fits with
/// γ ∈ [gamma_min_deg, gamma_max_deg]: κ = Σ x·worst / Σ x² (the minimiser of Σ (worst − κx)²).
struct LawFit {
  double kappa = 0.0;
  double worst_rel_residual = 0.0;  ///< max over the points of |worst − κx| / worst
  int points = 0;                   ///< 0: no point in range (κ = 0)
};
LawFit FitLawCoefficient(const std::vector<StudyFit>& fits, double gamma_min_deg, double gamma_max_deg);

/// Runs (a)–(d) on `config`'s scanner (its laser aperture is overridden per part).
ConeStudy RunConeStudy(const LaserScannerConfig& config, const ConeStudyOptions& options = {});

}  // namespace seatwin::studies
