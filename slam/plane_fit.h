#pragma once
/// @file
/// Weighted-PCA plane with its covariance (Ch.2 §3.2, Eq (23)–(28)), and the derivatives that pICP needs to
/// propagate the reference points' noise through the plane.
///
/// ## The weight exponent
/// Eq (23) is the likelihood of a point r_j given the plane νᵀx = d: the residual vector (νᵀr_j − d)·ν
/// weighted by P_rj⁻¹. Replacing P_rj by the sphere of the same trace, P_rj ≈ (Tr P_rj / 3)·I, turns the
/// exponent into (νᵀr_j − d)²·3/Tr P_rj, so the log-likelihood to maximise (Eq (24)) is
///   ℓ = −½ Σ_j w_j (νᵀr_j − d)²  with  w_j = 3 / Tr P_rj   (units m⁻², ℓ dimensionless).
/// The exponent is therefore −1, not the −2 of the extracted text: with Tr(P)⁻² the objective would carry
/// units of m⁻², the relative weights of points with different covariances would be squared, and the
/// Hessian of Eq (28) would no longer be an information matrix (its inverse would not be a covariance in
/// m²). The same w_j go into p_µ (Eq (26)) and the scatter of Eq (27).
///
/// `PlaneWeights::kNormalVariance` (the default in pICP) refines the isotropic approximation once: after a
/// first trace-weighted fit it refits with w_j = 1/(ν̂ᵀ P_rj ν̂), the exact variance of r_j along the
/// normal, which matters for bathymetric points (metres of horizontal, centimetres of vertical error).
///
/// ## Covariance (Eq (28))
/// With the scatter C = Σ w_j (r_j − p_µ)(r_j − p_µ)ᵀ = Σ λ_k e_k e_kᵀ (λ_0 ≤ λ_1 ≤ λ_2, ν = e_0), the Hessian of
/// −ℓ restricted to the tangent space of ‖ν‖ = 1 (ν = ν̂ + α_1 e_1 + α_2 e_2) and to the offset d' = d − νᵀp_µ is
/// block diagonal: diag(λ_1, λ_2, Σ w_j). Its inverse is −H⁺ of Eq (28):
///   P_ν = e_1e_1ᵀ/λ_1 + e_2e_2ᵀ/λ_2,  P_d' = 1/Σ w_j,  uncorrelated at the centroid,
/// so the variance of the signed distance s(x) = νᵀ(x − p_µ) of a fixed point x is
///   σ²_plane(x) = (e_1ᵀ(x − p_µ))²/λ_1 + (e_2ᵀ(x − p_µ))²/λ_2 + 1/Σ w_j.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "slam/point_cloud.h"

namespace seatwin::slam {

enum class PlaneWeights {
  kTrace,           ///< w = 3/Tr P (Eq (24)–(27) with the exponent derived above)
  kNormalVariance,  ///< one refit with w = 1/(νᵀPν)
};

/// A fitted plane νᵀx = d through p_µ.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();      ///< ν, unit; sign: ν·(0,0,1) ≥ 0 (NED: points down)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();     ///< p_µ (Eq (26))
  double d = 0.0;                                         ///< νᵀp_µ
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< λ_0 ≤ λ_1 ≤ λ_2 of the weighted scatter (m²·m⁻²)
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  ///< columns e_0 = ν, e_1, e_2
  double weight_sum = 0.0;                                     ///< Σ w_j (m⁻²)
  std::vector<double> weights;                                 ///< w_j, index-aligned with the input
  bool valid = false;  ///< false for < 3 points or a scatter without two in-plane directions

  /// s(x) = νᵀ(x − p_µ), the signed distance of x to the plane (m).
  double Distance(const Eigen::Vector3d& x) const { return normal.dot(x - centroid); }
  /// σ²_plane(x), the variance of s(x) from the plane's own uncertainty (Eq (28)).
  double DistanceVariance(const Eigen::Vector3d& x) const;
  /// P_ν (3×3, rank 2) and P_d' (at the centroid).
  Eigen::Matrix3d NormalCovariance() const;
};

/// Fits the plane to the points `idx` of `cloud`. @pre every index < cloud.size().
Plane FitPlane(const PointCloud& cloud, const std::vector<std::uint32_t>& idx, PlaneWeights weights);

/// The same into `out`, reusing its storage (no allocation once `out->weights` has the capacity).
void FitPlane(const PointCloud& cloud, const std::vector<std::uint32_t>& idx, PlaneWeights weights, Plane* out);

/// ∂s(x)/∂r_j for each input point j (1×3 rows), with x fixed, to first order (eigenvector perturbation of
/// the scatter; weights held fixed). Used to propagate the reference noise into pICP's covariance.
std::vector<Eigen::RowVector3d> DistanceJacobianWrtPoints(const Plane& plane, const PointCloud& cloud,
                                                          const std::vector<std::uint32_t>& idx,
                                                          const Eigen::Vector3d& x);

}  // namespace seatwin::slam
