#pragma once
/// @file
/// The scanner's camera behind its flat viewport Ω_C = {π_C, t_C} (Palomer Ch.4 §4.1.3): exact pixel →
/// ray in water, and point in water → pixel by the 1-D Snell-invariant solve (docs/physics.md §1.3).
///
/// Frame C: the camera optical frame (pinhole.h), projection centre at the origin. Points and rays in C,
/// metres; pixels as in pinhole.h.

#include <Eigen/Core>

#include "optics/flat_port.h"
#include "optics/pinhole.h"

namespace seatwin::optics {

/// A camera ray after the port: r_u,2 of the thesis (Ch.4 §3.1), origin on the outer interface.
struct CameraRay {
  bool valid = false;  ///< false: undistortion failed or the ray was totally reflected
  Ray3 water;          ///< in C
};

/// Projection of a point into the image.
struct CameraProjection {
  bool valid = false;     ///< false: the point is not beyond the port or behind the camera
  bool in_image = false;  ///< valid and inside the sensor
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d outer_point = Eigen::Vector3d::Zero();  ///< crossing of π_C,1, for the occlusion test
  int iterations = 0;                                     ///< of the port solve
};

/// Pinhole + flat port. Immutable.
class RefractiveCamera {
 public:
  RefractiveCamera(const PinholeIntrinsics& intrinsics, const FlatPortGeometry& port)
      : pinhole_(intrinsics), port_(port) {}

  const Pinhole& pinhole() const { return pinhole_; }
  const FlatPort& port() const { return port_; }

  /// Pixel → undistort → ray r_u,0 → refraction at π_C,0 and π_C,1 → r_u,2 (exact).
  CameraRay PixelToWaterRay(const Eigen::Vector2d& uv_px) const;

  /// Point in the outside medium (frame C) → pixel, with the Halley solve of FlatPort::ProjectInward.
  CameraProjection Project(const Eigen::Vector3d& p_C) const;

  /// The same projection with the Gauss–Newton baseline (benchmark only).
  CameraProjection ProjectGaussNewton(const Eigen::Vector3d& p_C) const;

 private:
  CameraProjection Finish(const PortProjection& pp) const;
  Pinhole pinhole_;
  FlatPort port_;
};

}  // namespace seatwin::optics
