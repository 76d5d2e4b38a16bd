#pragma once
/// @file
/// Calibration step 4 (Palomer Ch.6 §4.1.4): the laser viewport Ω_L = {π_L, t_L} from underwater scans of
/// projection planes, with the in-air laser and mirror (Π, C_t_L: step 2) and the camera (steps 1, 3) known.
/// Runs on (step, point) pairs from a lab's images as from rendered ones.
///
/// Inputs: for each detected stripe pixel of step s on view i, the point P_C where its camera water ray
/// meets the projection plane π_i (the star of Fig 8; π_i from the board beside the laser area, located
/// through the calibrated Ω_C). Frames: C, metres, radians.
/// Unknowns: the port normal n = (n0 + u·e1 + v·e2)/|·| (calib_camera_viewport.h's tilt parameters about
/// the nominal n0), the inner offset d, the thickness t (fixed unless asked), and per point the fan angle α_k
/// of the laser ray that lit it (a nuisance, eliminated by Ceres' Schur complement).
/// Residual of one point (the point-to-laser-ray error; the thesis triangulates with the ray model and
/// compares the point, which at the optimum measures the same miss along the camera ray instead):
///   r0 = R_CL·[cos α, sin α, 0]; p1 = t_CL + λ1·r0 on the mirror plane of step s; r1 = r0 − 2(r0·m)m;
///   p2 = p1 + λ2·r1 on n·p = d; r2 = Snell(r1; n_a → n_g); p3 = p2 + (t/(n·r2))·r2; r3 = Snell(r2; n_g → n_w);
///   e = r3 × (P_C − p3)                                                                              (L1)
/// (|e| = the distance of P_C to the water ray r_α,3, metres). Result: least squares (Ceres LM, autodiff)
/// and the covariance σ̂²·(JᵀJ)⁻¹ of (u, v, d, t), σ̂² = 2·cost/(points − 3) (two residual degrees of
/// freedom a point, one taken by α_k, three by the port).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "optics/laser_projector.h"

namespace seatwin::optics {

/// One stripe point on a projection plane.
struct LaserPlanePoint {
  double step = 0.0;                              ///< mirror step that lit it
  Eigen::Vector3d P_C = Eigen::Vector3d::Zero();  ///< camera ray ∩ projection plane, metres
};

struct LaserViewportOptions {
  bool estimate_thickness = false;
  int max_iterations = 200;
  bool covariance = true;  ///< false: skipped (a dense SVD over every parameter, the fan angles included)
};

struct LaserViewportResult {
  FlatPortGeometry port;                                 ///< the estimated Ω_L
  Eigen::Vector4d parameters = Eigen::Vector4d::Zero();  ///< (u, v, d, t)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< of (u, v, d, t); t's row and column 0 when fixed
  double sigma_hat_m = 0.0, rms_m = 0.0;                 ///< fitted residual scale per component; rms of |e|
  int points = 0, iterations = 0;
  bool converged = false, covariance_ok = false;
  std::string message;
};

/// The residual (L1) of one point and, if asked, its Jacobians (row-major 3×4 in (u, v, d, t), 3×1 in α).
/// `projector` gives Π, C_t_L and the indices; its port's normal is n0.
void LaserViewportResidual(const LaserProjector& projector, const LaserPlanePoint& point, const double* uvdt,
                           double alpha_rad, double* e3, double* J_port = nullptr, double* J_alpha = nullptr);

/// Estimates Ω_L from the points, starting from `nominal`'s port (whose normal is n0) and, per point, the
/// fan angle through P_C under the nominal port (LaserProjector::RayThrough).
/// @pre ≥ 3 points from ≥ 2 planes at different distances.
/// @throws std::invalid_argument with fewer than 3 points (Ceres would abort the process on it).
LaserViewportResult CalibrateLaserViewport(const LaserProjector& nominal, const std::vector<LaserPlanePoint>& points,
                                           const LaserViewportOptions& options = {});

}  // namespace seatwin::optics
