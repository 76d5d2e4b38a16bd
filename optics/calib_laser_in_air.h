#pragma once
/// @file
/// Calibration step 2 (Palomer Ch.6 §4.1.2), its joint refinement: the in-air laser and mirror–galvanometer
/// Π = {ρ, δ, C_t_M} and the laser pose C_t_L from stripe points on projection planes in air, starting from a
/// nominal description (the design values). The thesis's closed-form start (per-step planes, axis from
/// consecutive intersections, ρ from their angles, the laser plane by reflection) is not built: the
/// refinement starts from the nominal instead.
///
/// STATUS (issue 20 item 3, not finished): recovered exactly from noise-free points (parameters to 1e-6,
/// rays to 1e-12; ≈ 270 LM iterations: the valley is long) and the Jacobians are checked; but with 0.3 px noise
/// from the nominal it slides 4–12 cm along the near-degenerate valleys (δ ↔ axis position ↔ laser origin;
/// mirror zero angle ↔ laser rotation about the axis, exact for δ = 0), with or without a 1 mm prior on δ,
/// while reporting σ(t_CL) of millimetres. Do not use its result as a calibration yet.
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
  int points = 0, iterations = 0;
  bool converged = false, covariance_ok = false;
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

/// Estimates Π and C_t_L from `points`, starting from `nominal` (its mirror, laser pose, fan and port).
/// @pre points from ≥ 3 planes and ≥ 3 steps, with end points.
/// `delta_prior_sigma_m` > 0 adds the prior residual (δ − δ_nominal)/σ_prior·σ̂_px (the mirror's datasheet
/// tolerance; δ is weakly observable from a short arc of virtual sources), in units of `point_sigma_m`.
struct InAirLaserOptions {
  int max_iterations = 1000;
  double delta_prior_sigma_m = 0.0;  ///< 0: no prior
  double point_sigma_m = 1e-4;       ///< the expected point residual scale, to weight the prior
};
InAirLaserResult CalibrateLaserInAir(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points,
                                     const InAirLaserOptions& options = {});

}  // namespace seatwin::optics
