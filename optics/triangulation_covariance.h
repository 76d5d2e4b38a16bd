#pragma once
/// @file
/// The per-point covariance of a cone triangulation from the stripe pixel's noise (first order): the
/// point p_C(u, v) = cone ∩ water ray of pixel (u, v) (refractive_camera.h, triangulation.h), its Jacobian
/// J = ∂p_C/∂(u, v) by central differences of that same chain, and
///     Σ_p = J Σ_uv Jᵀ                                                     (covariance propagation)
/// with Σ_uv the pixel covariance (the detector's column noise; the row is exact when Σ_uv(1,1) = 0).
/// Σ_p has rank ≤ 2: the points of one step lie on its cone, so pixel noise moves a point within the cone's
/// tangent plane only. Frame C (the camera's optical frame), metres; pixels (column, row).

#include <Eigen/Core>

#include "optics/refractive_camera.h"
#include "optics/triangulation.h"

namespace seatwin::optics {

/// A cone triangulation with its first-order covariance.
struct TriangulationWithCovariance {
  bool valid = false;
  Eigen::Vector3d p_C = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 2> J_C_px = Eigen::Matrix<double, 3, 2>::Zero();  ///< ∂p_C/∂(u, v), m/px
  Eigen::Matrix3d cov_C_m2 = Eigen::Matrix3d::Zero();                        ///< J Σ_uv Jᵀ, m²
};

/// Triangulates pixel `uv_px` of `sheet` with the cone and propagates `pixel_cov_px2` (px²) through it;
/// `h_px` the central-difference step. Invalid when the pixel or one of its four neighbours ±h fails to
/// triangulate. @pre pixel_cov_px2 symmetric positive semi-definite, h_px > 0
TriangulationWithCovariance TriangulateConeWithCovariance(const RefractiveCamera& camera, const StepSheet& sheet,
                                                          const Eigen::Vector2d& uv_px,
                                                          const Eigen::Matrix2d& pixel_cov_px2, double h_px = 1e-3);

}  // namespace seatwin::optics
