#pragma once
/// @file
/// Pinhole camera with Brown–Conrady distortion (radial k1–k3, tangential p1–p2), the OpenCV model the
/// thesis calibrates in air (Palomer Ch.4 §4.1.1).
///
/// Camera (optical) frame C: origin at the projection centre, z forward along the optical axis, x right,
/// y down (image rows). Normalised coordinates x = X/Z, y = Y/Z; distorted
///   r² = x² + y²,  k = 1 + k1 r² + k2 r⁴ + k3 r⁶,
///   x_d = x k + 2 p1 x y + p2 (r² + 2x²),   y_d = y k + p1 (r² + 2y²) + 2 p2 x y,
/// pixel u = fx x_d + cx, v = fy y_d + cy (pixel centres at integer coordinates).

#include <Eigen/Core>

namespace seatwin::optics {

/// Intrinsics and distortion (pixels; dimensionless coefficients).
struct PinholeIntrinsics {
  int width_px = 1280;
  int height_px = 1024;
  double fx_px = 1400.0;
  double fy_px = 1400.0;
  double cx_px = 639.5;
  double cy_px = 511.5;
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;  ///< radial
  double p1 = 0.0, p2 = 0.0;            ///< tangential
};

/// The distortion model and its inverse.
class Pinhole {
 public:
  explicit Pinhole(const PinholeIntrinsics& k) : k_(k) {}
  const PinholeIntrinsics& intrinsics() const { return k_; }

  /// Undistorted normalised → distorted normalised coordinates (and the 2×2 Jacobian if requested).
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;

  /// Inverse of Distort by Newton's method with the analytic Jacobian, from the series inverse of the
  /// radial factor; stops after a step below 1e-9 (quadratic convergence: the error is then below 1e-17);
  /// `converged` false when 20 iterations did not get there (strong distortion outside its valid radius).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_d, bool* converged = nullptr) const;

  /// Pixel of a normalised undistorted point.
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& xy) const;

  /// Normalised undistorted point of a pixel.
  Eigen::Vector2d FromPixel(const Eigen::Vector2d& uv, bool* converged = nullptr) const;

  /// True when the pixel lies in [−0.5, w − 0.5) × [−0.5, h − 0.5).
  bool InImage(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < k_.width_px - 0.5 && uv.y() < k_.height_px - 0.5;
  }

 private:
  PinholeIntrinsics k_;
};

}  // namespace seatwin::optics
