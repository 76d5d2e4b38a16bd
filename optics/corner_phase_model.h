#pragma once
/// @file
/// The pixel-locking error of a sub-pixel chessboard-corner detector, modelled and removed (calibration
/// step 1's detector error model; docs/laser.md §9.5).
///
/// cv::cornerSubPix on sharp edges (blur σ ≈ 0.7 px) is pulled towards the pixel grid: its error is a
/// deterministic function of where the true corner falls inside its pixel and of how its two edges cross the
/// grid (0.042 px rms on the default camera with the image noise off, 3× the 0.014 px the noise adds). Its
/// pattern over a board is regular (the corner grid samples the phase regularly), so it does not average out
/// like noise: it biased fx by +0.2 px = 2σ of the independent-error covariance. The model
///
///   e(u_px, θ) = Σ_j Σ_a c_ja · b_j(φ) · o_a(θ)                                                  (C1)
///
/// with the corner's sub-pixel phase φ = u − round(u) (pixel centres at integers, pinhole.h), the Fourier basis
/// b_j(φ) ∈ {1, cos 2π(m φ_u + n φ_v), sin 2π(m φ_u + n φ_v)}, (m, n) ∈ {(1, 0), (−1, 1), (0, 1), (1, 1)}, and
/// the edge-direction basis o_a(θ) ∈ {1, cos 2θ_x, sin 2θ_x, cos 2θ_y, sin 2θ_y} (θ_x, θ_y the image directions of
/// the board's x and y grid lines at the corner, radians; π-periodic, so a board turned by 180° is the same),
/// 9 × 5 = 45 coefficients per image axis. It is fitted by least squares to the reprojection residuals of a
/// calibration whose geometry is known (step 1: r = ũ − u(K, dist, X_CT; p_T), evaluated at the reprojection
/// u, the best estimate of the true corner): the truth is never needed, so a lab fits it from its own images.
/// A detected corner ũ is corrected by the fixed point u = ũ − e(u, θ) (C2), iterated from u = ũ until a step is
/// below 1e-9 px (a contraction while |∂e/∂u| < 1: ≈ 0.3 for the default camera's fitted model).
///
/// Measured (default camera, 48 in-air views, seed 1, image noise off): corner error against the true
/// projections 0.042 → 0.012 px rms; fx error +0.200 → +0.004 px (throwaway program, docs/laser.md §9.5).

#include <Eigen/Core>
#include <span>
#include <vector>

namespace seatwin::optics {

/// Number of coefficients of (C1) per image axis.
inline constexpr int kCornerPhaseTerms = 45;

/// Where a corner is and how its grid lines run, the arguments of (C1).
struct CornerSite {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  ///< the corner (true, or its best estimate)
  double theta_x_rad = 0.0, theta_y_rad = 0.0;      ///< image directions of the board's x and y grid lines
};

/// (C1) with its coefficients (45 per axis: column 0 the u error, column 1 the v error, px).
struct CornerPhaseModel {
  Eigen::Matrix<double, kCornerPhaseTerms, 2> coefficients = Eigen::Matrix<double, kCornerPhaseTerms, 2>::Zero();

  /// e(site), px: the detected minus the true corner (C1).
  Eigen::Vector2d Error(const CornerSite& site) const;
  /// The corner whose detection is `detected_px` (C2), the grid-line directions as given.
  Eigen::Vector2d Correct(const Eigen::Vector2d& detected_px, double theta_x_rad, double theta_y_rad) const;
};

/// The 45 basis values b_j(φ)·o_a(θ) of (C1) at `site` (index j + 9·a).
Eigen::Matrix<double, kCornerPhaseTerms, 1> CornerPhaseBasis(const CornerSite& site);

/// Least-squares coefficients of (C1) from residuals (detected − model, px) at their sites.
/// @pre sites.size() == residuals_px.size() ≥ 2·kCornerPhaseTerms, and the sites spread over phases and
/// directions (else the fit is rank deficient: column-pivoted QR then sets the undetermined terms to zero)
CornerPhaseModel FitCornerPhaseModel(std::span<const CornerSite> sites, std::span<const Eigen::Vector2d> residuals_px);

/// Grid-line directions (θ_x, θ_y) of each corner of a detected `corners_x` × `corners_y` grid (x fastest,
/// ChessboardCorners_T's order): central differences of the neighbours (one-sided at the edges).
/// @pre corners_px.size() == corners_x·corners_y, corners_x, corners_y ≥ 2
std::vector<Eigen::Vector2d> GridLineDirections(std::span<const Eigen::Vector2d> corners_px, int corners_x,
                                                int corners_y);

/// Every corner of a detected grid corrected by (C2).
std::vector<Eigen::Vector2d> CorrectGridCorners(const CornerPhaseModel& model,
                                                std::span<const Eigen::Vector2d> corners_px, int corners_x,
                                                int corners_y);

}  // namespace seatwin::optics
