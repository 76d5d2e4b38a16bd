#pragma once
/// @file
/// Calibration step 2 (Palomer Ch.6 §4.1.2): the in-air laser and mirror–galvanometer Π = {ρ, δ, C_t_M}
/// and the laser pose C_t_L from stripe points on projection planes in air: the thesis's closed-form start
/// (InAirLaserClosedForm: per-step planes (C1), the axis orthogonal to all their normals (C2), ρ from their
/// turn per step (C3), a point of the axis (C4), the fan plane by reflection (C5)), then the joint
/// refinement (A1) with datasheet priors (A2).
///
/// Why it drifted 4–12 cm from the nominal under 0.3 px noise (issue 20, before the priors): three
/// directions of the 12 parameters are not, or barely, observable from stripe points in air —
///  1. the laser's focal point within its own fan plane (t_CL along x_L, y_L): exactly unobservable unless
///     the stripe's end points (the fan's edge rays) are seen; the default 55° fan is wider than the
///     camera's 35° field, so they never are (with α free per point, any origin in the fan plane gives the
///     same sheets);
///  2. the mirror's roll ε about its axis (w_M x): the laser turned by 2ε about the axis gives the same
///     rays exactly for δ = 0; for δ ≠ 0 the virtual sources move by 2δ(R(ε) − I)·m(s), a few µm after the
///     other parameters absorb it;
///  3. δ itself: its shift 2δ·m(s) of the virtual sources is nearly absorbed by the axis position over the
///     19° arc (linearised σ(δ) ≈ 13 mm at the truth for a 2 mm δ).
/// The valley they span is curved: the linearised covariance (mm) underestimated the drift (decimetres)
/// while the χ² fell by ≈ χ²₁₂ along it, i.e. the data could not tell the drifted solutions from the truth
/// (measured: docs/laser.md §9.4). Not a noise-weighting problem, nor the start.
/// The fix is the priors (A2), the datasheet knowledge a lab has anyway: residuals
///   (δ − δ0)·σ_p/σ_δ,  w_M,x·σ_p/σ_roll,  [R_CLᵀ(t_CL − t0_L)]_{x,y}·σ_p/σ_focal,
/// in units of the point residual σ_p; with them the covariance is honest (σ of an unobservable direction ≈
/// its prior σ) and the estimates land within 3σ of the truth. Set a σ to 0 to drop its prior (the
/// noise-free recovery test does: the noise-free optimum is exact).
///
/// Inputs: per stripe point, its mirror step, P_C (camera ray ∩ plane, frame C, metres) and whether it is
/// an end of the stripe (the fan's edge rays α0, α1: the thesis's groups P↑, P↓, which fix the laser's focal
/// point within its fan plane; interior points only fix each step's sheet).
/// Unknowns (13 parameters, 12 free): ρ; δ; R_CM = R0_M·Exp(w_M) (3; its rotation about its own axis x_M is
/// nearly undone by the laser rotated by 2ε about the axis, exactly only for δ = 0: ill-conditioned, kept
/// free); t_CM = t0_M + a·b1 + b·b2 (2: b1 =
/// y, b2 = z of the nominal mirror frame, ⟂ its axis x_M: the position along the axis is unobservable);
/// t_CL (3); R_CL = R0_L·Exp(w_L) (3) with w_L's z fixed at 0 (a rotation about z_L only renames α); per interior point
/// its fan angle α_k, and the two edge angles α0, α1 shared by all end points. Residual (A1): the point-to-laser-ray
/// error of calib_laser_viewport.h (L1) with this model: r0 = R_CL· [cos α, sin α, 0] from t_CL, reflected on {m(s)·(p
/// − t_CM) = δ}, m(s) = R_CM·Rx(s·ρ)·z_M, through the laser port slab (in air: its offset does not matter, its nominal
/// normal and thickness are used), e = r3 × (P − p3), metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "optics/laser_projector.h"

namespace seatwin::optics {

/// One stripe point on a projection plane in air.
struct InAirLaserPoint {
  double step = 0.0;
  Eigen::Vector3d P_C = Eigen::Vector3d::Zero();
  int end = 0;  ///< 0 interior, −1 the α0 end of the stripe, +1 the α1 end
};

/// The estimate: Π, C_t_L and the fan's edge angles, with the covariance of the 13 parameters in the
/// order (ρ, δ, w_M (3), a, b, t_CL (3), w_L (3)) (radians, metres; w about the nominal frames' axes; the
/// fixed w_L z has a zero row and column).
struct InAirLaserResult {
  GalvoMirror mirror;
  Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();
  double alpha_begin_rad = 0.0, alpha_end_rad = 0.0;
  Eigen::Matrix<double, 13, 1> parameters = Eigen::Matrix<double, 13, 1>::Zero();  ///< in the covariance's order
  Eigen::Matrix<double, 13, 13> covariance = Eigen::Matrix<double, 13, 13>::Zero();
  double sigma_hat_m = 0.0, rms_m = 0.0;
  double final_cost = 0.0;  ///< ½Σr² of (A1) + (A2) at the estimate
  int points = 0, iterations = 0;
  bool converged = false, covariance_ok = false;
  bool closed_form_ok = false;  ///< the closed-form start was used (false: the nominal)
  std::string message;
};

/// The 13 parameters of a (mirror, X_CL) pair relative to the nominal frames of `nominal` (the inverse of the
/// result's model; for tests and reports): t_CM is first moved along the pair's own axis into the plane
/// t0_M + span(b1, b2), the equivalent mirror the estimate is expressed as.
Eigen::Matrix<double, 13, 1> InAirLaserParameters(const LaserProjector& nominal, const GalvoMirror& mirror,
                                                  const Eigen::Isometry3d& X_CL);

/// The residual (A1) of one point at the 13 parameters and fan angle α; optional Jacobians (row-major 3×13
/// and 3×1) by forward-mode automatic differentiation.
void InAirLaserResidual(const LaserProjector& nominal, const InAirLaserPoint& point, const double* params13,
                        double alpha_rad, double* e3, double* J_params = nullptr, double* J_alpha = nullptr);

/// The closed-form start (C1)–(C5): ρ, the axis (direction and a point) and the fan plane from the points;
/// the mirror's roll, δ, the focal point's place in the fan plane, the fan's x_L and its edges from
/// `nominal`. `ok` false (and the nominal returned) with fewer than 3 steps seen on ≥ 2 planes each.
struct InAirLaserStart {
  GalvoMirror mirror;
  Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();
  bool ok = false;
};
InAirLaserStart InAirLaserClosedForm(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points);

/// Options of the refinement. Prior σ's are the datasheet tolerances about `nominal` (0: no prior).
struct InAirLaserOptions {
  int max_iterations = 1000;
  bool closed_form_start = true;               ///< false: start from the nominal
  const InAirLaserStart* start = nullptr;      ///< if set, start here (for studies of the cost surface)
  double delta_prior_sigma_m = 0.0005;         ///< δ
  double mirror_roll_prior_sigma_rad = 0.035;  ///< the mirror's zero about its axis (2°)
  double focal_point_prior_sigma_m = 0.005;    ///< the laser origin within its fan plane
  double point_sigma_m = 1e-4;                 ///< the expected point residual scale, to weight the priors
  /// with priors: solve once more from the estimate with point_sigma_m = the fitted σ̂ (so the priors weigh
  /// what their σ says whatever the detector's noise; without it a prior-held σ is off by σ̂/point_sigma_m)
  bool rescale_priors = true;
  /// the covariance (Ceres's dense SVD over every parameter, the fan angles included: minutes for thousands
  /// of points; false skips it, e.g. when calib_laser_joint.h's refinement follows)
  bool covariance = true;
};

/// Estimates Π and C_t_L from `points` by (A1) + (A2), from the closed-form start (or `nominal`'s mirror and
/// laser pose); `nominal` also gives the parameters' frames, the fan, the port and the priors' centres.
/// @pre points from ≥ 3 planes and ≥ 3 steps.
/// @throws std::invalid_argument with no point and no prior (Ceres would abort the process on it).
InAirLaserResult CalibrateLaserInAir(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points,
                                     const InAirLaserOptions& options = {});

}  // namespace seatwin::optics
