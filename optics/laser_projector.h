#pragma once
/// @file
/// The laser side of the scanner (Palomer Ch.4 §3.1, Fig. 3): a line laser L emits a fan, a galvanometer
/// mirror Π = {ρ, δ, C_t_M} reflects it, the laser viewport Ω_L = {π_L, t_L} refracts it into the water.
///
/// Frames (all poses in the camera frame C, metres):
///  - L, the laser: the fan lies in L's x–y plane (z_L is the fan-plane normal); the ray at fan angle α
///    leaves the origin of L along r_α,0 = R_CL·[cos α, sin α, 0].
///  - M, the mirror–galvanometer: the rotation axis is x_M through the origin of M. At mechanical step s the
///    mirror normal is m(s) = R_CM·Rx(s·ρ)·z_M and the reflecting surface is the plane at distance δ from
///    the axis along m(s): {p : m·(p − t_CM) = δ}.
/// Light path: r_α,0 → reflection on the mirror (r_α,1) → π_L,0 (r_α,2) → π_L,1 (r_α,3, in water).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "optics/flat_port.h"
#include "optics/refraction.h"

namespace seatwin::optics {

/// Mirror–galvanometer model Π (angles in radians, lengths in metres).
struct GalvoMirror {
  double step_rad = 0.008 * 3.14159265358979323846 / 180.0;  ///< ρ, mechanical rotation per step
  double surface_offset_m = 0.002;                           ///< δ, mirror surface to rotation axis
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();    ///< pose of M in C
};

/// The mirror plane at one step, precomputed.
struct MirrorAtStep {
  Plane3 plane;            ///< in C; normal m(s)
  double angle_rad = 0.0;  ///< s·ρ
};

/// One traced laser ray.
struct LaserRay {
  bool valid = false;  ///< false: misses the mirror or the port, or total internal reflection
  bool tir = false;
  Eigen::Vector3d mirror_point = Eigen::Vector3d::Zero();  ///< where r_α,0 meets the mirror
  Ray3 air;                                                ///< r_α,1 (after the mirror)
  Ray3 water;                                              ///< r_α,3, origin on π_L,1
};

/// Laser + mirror + laser port. Immutable.
class LaserProjector {
 public:
  /// @param X_CL laser pose in C; @param alpha_begin_rad, alpha_end_rad the fan's aperture [α0, α1].
  LaserProjector(const Eigen::Isometry3d& X_CL, const GalvoMirror& mirror, const FlatPortGeometry& port,
                 double alpha_begin_rad, double alpha_end_rad);

  const FlatPort& port() const { return port_; }
  const GalvoMirror& mirror() const { return mirror_; }
  const Eigen::Isometry3d& X_CL() const { return X_CL_; }
  double alpha_begin_rad() const { return alpha0_; }
  double alpha_end_rad() const { return alpha1_; }

  /// The mirror plane at (possibly fractional) step s.
  MirrorAtStep Mirror(double step) const;

  /// Traces the fan ray at angle α through the mirror at `mirror` and the port (exact).
  LaserRay Trace(double alpha_rad, const MirrorAtStep& mirror) const;

  /// Trace(α, mirror) and the derivative of the water ray r_α,3 in α, by forward-mode differentiation of
  /// the chain: d r_α,0/dα = R_CL·[−sin α, cos α, 0]; the mirror and interface hits p = o + t d with
  /// t' = −(n·o' + t n·d')/(n·d); reflection d' − 2(d'·m)m; refraction (docs/physics.md §1.1)
  /// t' = η d' + (η c' − c_t')m with c' = −m·d', c_t' = η² c c'/c_t. Units: m/rad and 1/rad.
  LaserRay TraceWithDerivative(double alpha_rad, const MirrorAtStep& mirror, Ray3* d_water_dalpha) const;

  /// The inverse of Trace: the fan ray whose water leg passes through the outside point p_C. The air rays
  /// after the mirror all come from the virtual source S (the laser origin mirrored in the mirror plane),
  /// so the flat-port forward solve from S (FlatPort::ProjectInward) gives the air direction; its reflection
  /// back in the mirror is the emitted direction, α its angle in the fan plane. The water ray (origin on
  /// π_L,1, through p_C) needs no forward trace; it is the fan ray r_α,3 when p_C lies on the sheet (off it,
  /// the emitted direction leaves the fan plane). Optionally α and d r_α,3/dα (as TraceWithDerivative).
  /// @return invalid when p_C is not beyond the port or the mirror hit is behind the laser.
  LaserRay RayThrough(const Eigen::Vector3d& p_C, const MirrorAtStep& mirror, double* alpha_rad = nullptr,
                      Ray3* d_water_dalpha = nullptr) const;

  /// Convenience: Trace(α, Mirror(step)).
  LaserRay Trace(double alpha_rad, double step) const { return Trace(alpha_rad, Mirror(step)); }

 private:
  Eigen::Isometry3d X_CL_;
  GalvoMirror mirror_;
  FlatPort port_;
  double alpha0_, alpha1_;
};

}  // namespace seatwin::optics
