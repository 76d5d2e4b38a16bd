#pragma once
/// @file
/// Calibration steps 2 and 4 as one least-squares problem (issue 20, the honest covariance; Palomer Ch.6
/// §4.1.2, §4.1.4): Π and C_t_L (the 13 parameters of calib_laser_in_air.h, the laser's turn about z_L fixed)
/// and Ω_L = (u, v, d) (calib_laser_viewport.h's tilt about the nominal laser-port normal n0 and inner offset;
/// the thickness held) over
///   the in-air points' error (A1) through the laser port in air (its normal n(u, v) matters, its offset not),
///   the underwater points' error (L1) through the laser port in water,
/// each weighted by 1/σ of its group (σ_air, σ_water: the fitted scales of the alternated steps), plus the
/// datasheet priors (A2) as (δ − δ0)/σ_δ, w_M,x/σ_roll, [R_CLᵀ(t_CL − t0_L)]_{x,y}/σ_focal. The steps alone
/// are a Nash point (step 2 minimises its error in Π with Ω_L held and step 4 the reverse); the joint problem
/// minimises the sum, and its Jacobian gives the covariance of all 16 at once.
///
/// Covariance: the per-point fan angles α_k eliminated by their Schur complement (one column each:
/// Π_k = I − j_k j_kᵀ/|j_k|²), S = Σ_k J_kᵀ Π_k J_k + J_priorᵀ J_prior over the 15 free parameters,
/// Σ_θ = σ̂²·S⁺ (σ̂² = 2·cost/dof, dof = points − 15 + prior rows: a point's 3-vector error has two degrees of
/// freedom, one taken by its α). The pseudo-inverse is taken on S scaled to a unit diagonal, eigenvalues below
/// 1e-24 of the largest dropped (calib_covariance.h's cut).
/// Influence (first order, the implicit function of the optimum): a move δP_k of point k moves the estimate by
///   δθ = −S⁺ J_kᵀ Π_k (∂e_k/∂P_k) δP_k,
/// which carries the upstream steps' errors (the camera's, the projection planes') into θ: the caller maps
/// them to the points (dP_k/dU) and adds G·Σ_U·Gᵀ, G = Σ_k (∂θ/∂P_k)(∂P_k/∂U).
/// Frames: C, metres, radians.

#include <Eigen/Core>
#include <vector>

#include "optics/calib_laser_in_air.h"
#include "optics/calib_laser_viewport.h"

namespace seatwin::optics {

using LaserJointVector = Eigen::Matrix<double, 16, 1>;
using LaserJointMatrix = Eigen::Matrix<double, 16, 16>;
using LaserJointInfluence = Eigen::Matrix<double, 16, 3>;

struct LaserJointInput {
  LaserProjector air;    ///< the nominal scanner in air: the parameters' frames, the priors' centres, n0, indices
  LaserProjector water;  ///< the nominal scanner in water (its laser port: n0, thickness, indices)
  std::vector<InAirLaserPoint> air_points;
  std::vector<LaserPlanePoint> water_points;
  double air_sigma_m = 1e-4, water_sigma_m = 1e-4;  ///< the groups' point σ (weights 1/σ)
  InAirLaserOptions priors;                         ///< its three prior σ's (0: off)
  int max_iterations = 200;
};

struct LaserJointResult {
  LaserJointVector parameters = LaserJointVector::Zero();           ///< (13 of calib_laser_in_air.h, u, v, d)
  LaserJointMatrix covariance = LaserJointMatrix::Zero();           ///< given the points; row/column 12 zero
  std::vector<LaserJointInfluence> air_influence, water_influence;  ///< ∂θ/∂P_k per point
  GalvoMirror mirror;
  Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();
  FlatPortGeometry laser_port;  ///< Ω_L in water
  double sigma_hat = 0.0;       ///< of the weighted residuals (≈ 1 when σ_air, σ_water are right)
  double rms_air_m = 0.0, rms_water_m = 0.0;
  int iterations = 0;
  bool converged = false;
};

/// Refines from (start13, start_uvd) (e.g. the alternated steps 2 and 4).
LaserJointResult RefineLaserJoint(const LaserJointInput& input, const Eigen::Matrix<double, 13, 1>& start13,
                                  const Eigen::Vector3d& start_uvd);

}  // namespace seatwin::optics
