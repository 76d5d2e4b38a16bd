#pragma once
/// @file
/// Calibration step 1 (Palomer Ch.6 §4.1.1): chessboard corners in an image and the in-air camera
/// intrinsics and distortion from many views, with OpenCV (the library the thesis used). OpenCV stays
/// inside calib_camera_in_air.cpp (tools/check_layers.py); this interface has Eigen types only.
///
/// Pixels as in pinhole.h (centres at integer coordinates, which is OpenCV's convention too); board points
/// in the target frame T (scenes/calib_target.h: z_T = 0, metres); camera optical frame C.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "optics/corner_phase_model.h"
#include "optics/pinhole.h"

namespace seatwin::optics {

/// A single-channel image in any linear unit (DN), row-major, width·height values.
struct GrayImageView {
  int width = 0, height = 0;
  const float* values = nullptr;
};

/// A single-channel image read from a file, values in the file's own unit (a 16-bit PNG holding the ADC's
/// DN reads as those DN; 8-bit as 0–255).
struct GrayImage {
  int width = 0, height = 0;
  std::vector<float> values;
  GrayImageView view() const { return {width, height, values.data()}; }
};

/// Reads a grey (or colour: converted to grey by OpenCV) 8- or 16-bit image, e.g. a lab's PNG (cv::imread).
/// @throws sim::InputError naming the file when it cannot be read.
GrayImage ReadGrayImage(const std::string& path);

/// Corners found in one image.
struct ChessboardDetection {
  bool found = false;
  std::vector<Eigen::Vector2d> corners_px;  ///< x fastest, as ChessboardCorners_T (OpenCV's order)
};

/// Detector settings.
struct ChessboardDetectorOptions {
  /// false: the classic cv::findChessboardCorners (quads, adaptive threshold): 0.15 s on a 1920 × 1200 view,
  /// but 15–20 s when the size is wrong; true: cv::findChessboardCornersSB (sector based, Duda & Frese
  /// 2018): 1.5 s whether or not the size is right (measured, loaded machine)
  bool sector_based = false;
  int subpix_half_window_px = 5;  ///< cornerSubPix window (2·h + 1)²
  int subpix_max_iterations = 50;
  double subpix_epsilon_px = 1e-4;
};

/// Inner corners of a `corners_x` × `corners_y` chessboard: the image scaled to 8 bit between its 0.5 % and
/// 99.5 % quantiles for cv::findChessboardCorners (adaptive threshold, normalise), then cv::cornerSubPix on the
/// linear float image (the gradient-orthogonality fixed point, sub-pixel). The order may come reversed
/// (a 180° turn of the board): OpenCV cannot tell, and calibrateCamera does not need to.
ChessboardDetection DetectChessboardCorners(const GrayImageView& image, int corners_x, int corners_y,
                                            const ChessboardDetectorOptions& options = {});

/// Step 1's options.
struct InAirCalibrationOptions {
  /// > 0 (both): every view is a corners_x × corners_y grid (x fastest) and the detector's pixel-locking error
  /// (corner_phase_model.h, (C1)) is fitted to the reprojection residuals and removed from the corners (C2),
  /// then the camera is calibrated again (`corner_passes` times); 0: the corners as given
  int corners_x = 0, corners_y = 0;
  int corner_passes = 3;
  /// the model is fitted only from ≥ this many corners per coefficient and axis (≥ 20 · 45 = 900 corners, 17
  /// views of a 9 × 6 board; the coefficients' noise then adds ≈ σ·√(45/900) ≈ 0.2σ to a corrected corner): a
  /// margin, not a measured limit; the quick set's 7 views (378 corners) stay as detected
  int min_corners_per_term = 20;
};

/// Result of step 1.
struct InAirCameraCalibration {
  PinholeIntrinsics intrinsics;
  /// σ of (fx, fy, cx, cy, k1, k2, p1, p2, k3), OpenCV's stdDeviationsIntrinsics (σ̂²·(JᵀJ)⁻¹ of the
  /// reprojection error, σ̂² from the residual with the degrees of freedom counted)
  Eigen::Matrix<double, 9, 1> sigma = Eigen::Matrix<double, 9, 1>::Zero();
  /// the full covariance of the same 9 (σ̂²·S⁻¹, S the reprojection normal matrix with each view's pose
  /// eliminated by its Schur complement; cv::projectPoints' Jacobians at the estimate, σ̂² = Σ|r|²/(2N − 9 −
  /// 6V − 90 when the corner model is fitted)): its diagonal is σ² (the correlations, e.g. of fx with fy and of k1, k2,
  /// k3, are what the later steps' covariance propagation needs)
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  double rms_px = 0.0;                  ///< reprojection rms over all corners (the corrected ones, if corrected)
  double rms_uncorrected_px = 0.0;      ///< the same of the corners as given (the first calibration)
  bool corners_corrected = false;       ///< the detector error model was fitted and removed
  CornerPhaseModel corner_model;        ///< its (C1) (zero when not fitted): apply to the other steps' corners
  std::vector<Eigen::Isometry3d> X_CT;  ///< per view
  std::vector<double> per_view_rms_px;  ///< per view
};

/// cv::calibrateCamera (Zhang's closed form, then LM on the reprojection error u(K, dist, X_CT; p_T) − ũ)
/// over the views' corners, with distortion (k1, k2, p1, p2, k3) as in pinhole.h; with the options' grid, the
/// corners' pixel-locking error fitted (C1) at the reprojections of the previous pass and removed (C2).
/// @pre points_T.size() == corners_px.size() ≥ 3, each pair of equal size ≥ 4 (= corners_x·corners_y with a grid)
InAirCameraCalibration CalibrateCameraInAir(const std::vector<std::vector<Eigen::Vector3d>>& points_T,
                                            const std::vector<std::vector<Eigen::Vector2d>>& corners_px, int width_px,
                                            int height_px, const InAirCalibrationOptions& options = {});

/// The board pose X_CT of one view from its corners by cv::solvePnP (iterative, the pinhole with its
/// distortion, no port): exact in air, a start for the underwater steps (the port's magnification makes it
/// a few percent too far). @pre ≥ 4 corners, not all collinear
Eigen::Isometry3d EstimateBoardPose(const PinholeIntrinsics& intrinsics, const std::vector<Eigen::Vector3d>& points_T,
                                    const std::vector<Eigen::Vector2d>& corners_px);

}  // namespace seatwin::optics
