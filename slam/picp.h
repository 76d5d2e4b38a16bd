#pragma once
/// @file
/// Probabilistic ICP between two submaps (Ch.2 §3): point-to-point association by individual compatibility
/// (Eq (20)–(22)) for the rough alignment, then point-to-plane through virtual points on weighted-PCA planes
/// (Eq (23)–(30)), each stage followed by weighted least squares (Eq (31)–(32)); association through the
/// χ²-ellipsoid support grid (§3.5) or the kd-tree / brute-force references.
///
/// Frames: `ref` points in I_ref, `new_cloud` points in I_new (slam/submap.h); q = X_{I_ref I_new}, the pose
/// of I_new in I_ref as a pose vector [x y z φ θ ψ] (so r ≈ q ⊕ n). q0 = N(q̂0, P_q0) is the initial guess,
/// e.g. the tail-to-tail ⊖x_ref ⊕ x_new of Eq (49)–(51).
///
/// ## Iteration
/// 1. Map the new points m_i = q̂ ⊕ n_i with C_i = J1⊕ P_q0 J1⊕ᵀ + J2⊕ P_ni J2⊕ᵀ and find the compatible sets
///    A_i against χ²_{3,α} (Eq (21)–(22)); P_q0 enters the gate, as in Eq (21), in every iteration.
/// 2. Point-to-point stage: the residual e_i = r_j − m_i of the most compatible r_j, weighted by
///    (P_rj + J2⊕ P_ni J2⊕ᵀ)⁻¹.
///    Point-to-plane stage: a new point with a non-empty A_i gets the plane Π_i fitted (slam/plane_fit.h) to
///    the `plane_points` reference points nearest to m_i. When A_i holds that many points (a large P_q0, as
///    in the thesis) these are the nearest members of A_i; when P_q0 is small A_i may hold only one or two
///    points, too few for a plane, which is why the neighbourhood is not restricted to A_i. The virtual point
///    a_i is the projection of m_i on Π_i (Eq (29)). The error a_i − m_i
///    is parallel to ν_i by construction, so its covariance (Eq (30) with Eq (21)) is informative only along
///    ν_i; using it with its pseudo-inverse is the same as the scalar residual s_i = ν_iᵀ(m_i − p_µ,i) with
///    variance ν_iᵀ J2⊕ P_ni J2⊕ᵀ ν_i + σ²_plane(m_i). That scalar form is what is solved (a full-rank 3-D
///    covariance would invent information along the plane and hide the degeneracy of a flat seabed).
///    With `centroid_residual` (the default) the point-to-plane stage uses, in place of each new point n_i,
///    the trace-weighted centroid n̄_i of its `plane_points` nearest new points (computed once, covariance
///    Σ w_k² P_nk): the residual is then ν_iᵀ(q̂ ⊕ n̄_i − p_µ,i), the distance between two neighbourhood
///    centroids of the same seabed along the reference normal. Deviation from Eq (29): a plane through the
///    centroid of points on a curved seabed lies off the surface by ≈ κ·E[ρ²]/2 (κ the curvature, ρ the
///    points' distances from the centroid), which biases the point-to-plane residual of every point on
///    the same bump the same way; the new neighbourhood's centroid lies off the surface by the same amount
///    when both clouds have the same density, so the bias cancels to first order. The new points' noise
///    reaches the covariance below through the centroid weights (neighbouring residuals share it).
///    Cost: the neighbourhoods come from an exact k-NN cache (`KNearestCache`, slam/kdtree.h: the tree is
///    searched only when a point moved too far for its cached neighbours to be provably the nearest), and a
///    plane is fitted to its neighbour set in ascending index order and refitted only when the set changes
///    (its order by distance does not change the plane).
/// 3. One Gauss–Newton step of Eq (32), Δ = (Jᵀ P_ξ⁻¹ J)⁻¹ Jᵀ P_ξ⁻¹ ξ, computed in the eigenbasis of the
///    scaled Hessian with the degenerate directions (below) left at their current value.
/// Deviation from Eq (31): the P_q0 term of Eq (21) is used for gating only, not in the weights P_ξ; the
/// registration is a measurement of q that the pose-based SLAM fuses with its own prior (Eq (52)), so
/// counting the prior's uncertainty as measurement noise would be wrong.
///
/// ## Stages and termination
/// - The point-to-point stage runs only when the guess is poor: when the prior's horizontal 1σ at the
///   mapped points, σ_g = median_i √λ_max([J1⊕ P_q0 J1⊕ᵀ]_xy), exceeds `point_to_point_min_sigma_m`;
///   otherwise registration starts in point-to-plane (σ_g is returned as `guess_sigma_m`). Deviation from
///   the thesis, which always starts point-to-point: on octree-subsampled submaps (≈ 1 m between points) the
///   nearest compatible point is rarely the same seabed point, so the point-to-point optimum lies on the
///   sampling lattice, up to half a spacing from the truth, and the point-to-point stage dragged the estimate
///   along weakly observable directions that the plane stage then leaves alone (seatwin bench picp-real on
///   the pockmarks survey: 0.29 m mean error with it, 0.14 m without, 0.17 m for the guess).
///   `point_to_point_min_sigma_m = 0` restores the thesis behaviour.
/// - The stage switches from point-to-point to point-to-plane when a step moves less than
///   `switch_translation_m` and `switch_rotation_rad` (Ch.2 Table 1: 1 cm).
/// - **Converged** means: in the last stage (point-to-plane, or point-to-point when the plane stage is
///   disabled) a step moved less than `converge_translation_m` and `converge_rotation_rad`. A perfect initial
///   guess therefore converges in a few iterations (switch, then one small step), with q̂ = the least-squares
///   optimum, not q̂0. A two-cycle (the step returns to the estimate of two iterations before, as when the
///   association set alternates between two configurations) is also converged, at the cycle's midpoint.
/// - kTooFewAssociations when fewer than `min_associations` residuals are formed in an iteration;
///   kMaxIterations when `max_iterations` pass; kDegenerate (reported instead of kConverged or
///   kMaxIterations) when the final scaled Hessian has eigenvalues below `degeneracy_ratio`·λ_max.
/// - Unobservable directions stay at the guess: after the last iteration the component of q̂ ⊖ q̂0 along
///   the degenerate eigenvectors of the final scaled Hessian is removed (to first order, in the centroid
///   twist coordinates below), so that motion the point-to-point stage made along them, which the planes
///   do not confirm, is undone. The cost does not change along those directions, so the system and the
///   covariance evaluated before the reset still hold.
///
/// ## Covariance
/// The Hessian H = Jᵀ P_ξ⁻¹ J treats the residuals as independent, but neighbouring point-to-plane residuals
/// share the reference points of their planes. The returned `covariance` is therefore the first-order
/// (sandwich) covariance of the estimate under independent point noise:
///   Cov(q̂) = H⁻¹ (Σ_i G_i P_ni G_iᵀ + Σ_j G_j P_rj G_jᵀ) H⁻¹,  G = Jᵀ P_ξ⁻¹ ∂ξ/∂(point),
/// where ∂ξ/∂r_j goes through the plane fit (`DistanceJacobianWrtPoints`). It is honest (NEES-consistent)
/// when the point errors are independent; submap points share navigation errors (the q_k of Eq (8)), which
/// no per-point covariance can express, so on real submaps it is optimistic (see the tests' report).
/// With `centroid_residual` the same first-order covariance is about 15 % optimistic on independent noise
/// (NEES 7.0–7.4 instead of 6 over 50 runs; tests/slam/picp_test.cpp), against 5.6 for the point residual.
/// Along degenerate directions the covariance is 10⁶ × that of the least-constrained observable direction:
/// effectively unbounded. A pose-based SLAM should then prefer `information` (H, which is simply small
/// along those directions) or skip the degenerate directions.
///
/// Degeneracy: H is re-expressed in centroid twist coordinates ξ = [δt', L·δθ'] — a translation and a small
/// world-frame rotation about the centroid c of the associated mapped points, the rotation scaled by L, their
/// RMS distance from c — so that every coordinate is in metres and rotations are not mixed with
/// translations by the lever arm from I_ref's origin. `hessian_eigenvalues` are its eigenvalues (m⁻²,
/// ascending) and `hessian_eigenvectors` its eigenvectors in ξ = [x y z, L·roll L·pitch L·yaw]: on a flat
/// seabed the three degenerate ones span x, y and yaw.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/gaussian.h"
#include "sim/pose.h"
#include "slam/association.h"
#include "slam/plane_fit.h"
#include "slam/point_cloud.h"

namespace seatwin::slam {

/// pICP configuration.
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | chi2 | – | 7.8147 | χ²_{3,0.95} gate of Eq (22) |
/// | association | – | kGrid | search structure (kGrid, kKdTree, kBruteForce: same result) |
/// | grid_cell_m | m | 0 (auto) | support-grid cell |
/// | max_iterations | – | 60 | over both stages |
/// | switch_translation_m, switch_rotation_rad | m, rad | 0.01, 0.001 | p2p → p2plane switch |
/// | converge_translation_m, converge_rotation_rad | m, rad | 1e-4, 1e-5 | convergence step |
/// | min_associations | – | 12 | fewer residuals end the registration |
/// | plane_points | – | 8 | nearest reference points used per plane (≤ kMaxPlanePoints = 64) |
/// | min_plane_points | – | 5 | fewer skip the point |
/// | max_plane_flatness | – | 0.1 | λ_0/λ_1 above this: not a plane, point skipped |
/// | plane_weights | – | kNormalVariance | see slam/plane_fit.h |
/// | degeneracy_ratio | – | 1e-3 | scaled-Hessian eigenvalue ratio flagged degenerate |
/// | use_point_to_point, use_point_to_plane | – | true | stages to run |
/// | degenerate_at_guess | – | true | reset the degenerate directions to the guess at the end (false: leave them where the iterations put them) |
/// | centroid_residual | – | true | point-to-plane residual of the new points' neighbourhood centroids |
/// | point_to_point_min_sigma_m | m | 1.0 | the point-to-point stage runs only when σ_g exceeds this (0: always) |
/// | robust_scale_m | m | 0 (off) | Geman–McClure scale c of the point-to-plane residuals (below) |
/// | estimate_rotation | – | true | false: translation only, the rotation held at the guess's (below) |
/// | residual_variance_factor | – | false | true: the covariance scaled by max(1, σ̂₀²), the a-posteriori variance factor (below) |
///
/// Options beyond the thesis, all off by default here (the tank's laser runs use the first two, docs/laser_slam.md, and
/// the multibeam runs the third, scenarios::EstimatorConfigFrom; docs/slam.md):
/// - `robust_scale_m` = c > 0 runs the point-to-plane stage as iteratively reweighted least squares: each residual's
///   weight 1/σ²_s is multiplied by (c² / (c² + s²))², the IRLS weight ψ(s)/s of the Geman–McClure cost
///   ρ(s) = (s²/2) / (1 + s²/c²), so that residuals beyond a few c (points whose own surface the reference did not
///   see, associated to a neighbouring one through a wide gate) stop pulling. The covariance is the sandwich above
///   with those weights.
/// - `estimate_rotation` = false solves Eq (32) for the translation alone (δq_rot = 0: in the scaled twist
///   coordinates ξ_rot = 0), the rotation staying at the guess's; the three rotation directions are reported as
///   degenerate (eigenvalue 0, eigenvectors the rotation axes), so `degenerate_directions` ≥ 3, the covariance along
///   them is effectively unbounded and a pose-based SLAM updates the translation rows only. For a sensor whose
///   navigation knows the relative attitude far better than a registration measures it (docs/laser_slam.md).
/// - `residual_variance_factor`: the first-order covariance assumes the residuals have the variances the point and
///   plane models give them. When the fit leaves them larger (clouds that disagree with each other beyond their
///   noise: a distorted submap, a wrong association set), the least-squares a-posteriori variance factor
///   σ̂₀² = cost / (n − p) exceeds 1 (n the last iteration's residuals, p the parameters solved for: 6, or 3 with
///   `estimate_rotation` false), and the covariance is multiplied by max(1, σ̂₀²) (never shrunk below the model's).
///   `variance_factor` reports σ̂₀² either way.
/// The most reference points a plane fit uses (`PicpConfig::plane_points` ≤ this).
inline constexpr int kMaxPlanePoints = 64;

struct PicpConfig {
  double chi2 = 7.8147;
  AssociationMethod association = AssociationMethod::kGrid;
  double grid_cell_m = 0.0;
  int max_iterations = 60;
  double switch_translation_m = 0.01;
  double switch_rotation_rad = 0.001;
  double converge_translation_m = 1e-4;
  double converge_rotation_rad = 1e-5;
  int min_associations = 12;
  int plane_points = 8;
  int min_plane_points = 5;
  double max_plane_flatness = 0.1;
  PlaneWeights plane_weights = PlaneWeights::kNormalVariance;
  double degeneracy_ratio = 1e-3;
  bool use_point_to_point = true;
  bool use_point_to_plane = true;
  double point_to_point_min_sigma_m = 1.0;
  double robust_scale_m = 0.0;
  bool estimate_rotation = true;
  bool residual_variance_factor = false;
  bool centroid_residual = true;
  bool degenerate_at_guess = true;

  std::string Validate() const;  ///< empty when valid
};

enum class PicpTermination { kConverged, kMaxIterations, kTooFewAssociations, kDegenerate };

/// Name of a termination reason ("converged", "max_iterations", "too_few_associations", "degenerate").
const char* ToString(PicpTermination t);

/// What a registration returns (all numerical outcomes are data).
struct RegistrationResult {
  sim::PoseVec q = sim::PoseVec::Zero();                 ///< X_{I_ref I_new}, the estimate
  sim::Matrix6d covariance = sim::Matrix6d::Identity();  ///< first-order covariance of q (see above)
  sim::Matrix6d information = sim::Matrix6d::Zero();     ///< H = Jᵀ P_ξ⁻¹ J at the last iteration (unscaled)
  PicpTermination termination = PicpTermination::kTooFewAssociations;
  int iterations = 0;
  int point_to_point_iterations = 0;
  int point_to_plane_iterations = 0;
  std::vector<int> associations;                              ///< residuals formed in each iteration
  std::vector<int> stage;                                     ///< 0 = point-to-point, 1 = point-to-plane, per iteration
  std::vector<double> step_m;                                 ///< translation norm of each iteration's step
  std::vector<double> step_rad;                               ///< rotation norm of each iteration's step
  sim::Vector6d hessian_eigenvalues = sim::Vector6d::Zero();  ///< scaled, ascending (m⁻²)
  sim::Matrix6d hessian_eigenvectors = sim::Matrix6d::Identity();  ///< columns, scaled coordinates
  int degenerate_directions = 0;                                   ///< eigenvalues below degeneracy_ratio·λ_max
  double lever_m = 1.0;                                            ///< L used in the scaling
  double cost = 0.0;             ///< Σ Mahalanobis² of the last iteration's residuals
  double variance_factor = 0.0;  ///< σ̂₀² = cost / (n − p) of the last iteration (see `residual_variance_factor`)
  double guess_sigma_m = 0.0;    ///< σ_g, the prior's median horizontal 1σ at the mapped points (m)
  std::string message;
};

/// Registers `new_cloud` (in I_new) to `ref` (in I_ref) from the initial guess q0 (pose of I_new in I_ref).
/// @pre config.Validate() is empty; covariances are symmetric positive definite.
RegistrationResult Register(const PointCloud& ref, const PointCloud& new_cloud, const sim::Gaussian6& q0,
                            const PicpConfig& config = {});

/// The same with a prebuilt reference search structure (to time association alone, or to register many
/// clouds against one reference). @pre `assoc` was built over `ref` with config.chi2.
RegistrationResult Register(const PointCloud& ref, const Associator& assoc, const PointCloud& new_cloud,
                            const sim::Gaussian6& q0, const PicpConfig& config);

/// The new cloud's neighbourhood centroids of `centroid_residual` (above): they depend on the new cloud and
/// `plane_points` only, so a cloud registered against several references needs them once.
struct NewCloudCentroids {
  PointCloud cloud;                     ///< per new point n_i: the centroid n̄_i and its covariance Σ w_k² P_nk
  std::vector<std::size_t> offsets{0};  ///< the neighbours of point i: [offsets[i], offsets[i+1])
  std::vector<std::uint32_t> idx;       ///< neighbour indices in the new cloud
  std::vector<double> w;                ///< normalised trace weights (sum 1 per point)
  int plane_points = 0;                 ///< the K they were computed with
};

/// The centroids of the `plane_points` nearest new points of every new point (frame and units of the cloud).
NewCloudCentroids ComputeNewCloudCentroids(const PointCloud& new_cloud, int plane_points);

/// The same as the first `Register` with the new cloud's centroids computed beforehand (bit-identical).
/// @pre with config.centroid_residual, `centroids` = ComputeNewCloudCentroids(new_cloud, config.plane_points).
RegistrationResult Register(const PointCloud& ref, const PointCloud& new_cloud, const NewCloudCentroids& centroids,
                            const sim::Gaussian6& q0, const PicpConfig& config);

/// Maps new points into the reference frame with the gate covariance of Eq (21) (the C_i above).
void MapNewPoints(const PointCloud& new_cloud, const sim::Gaussian6& q, std::vector<Eigen::Vector3d>* m,
                  std::vector<Eigen::Matrix3d>* C);

}  // namespace seatwin::slam
