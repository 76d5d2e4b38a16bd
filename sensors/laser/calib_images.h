#pragma once
/// @file
/// Passive (ambient-light) camera images of chessboard calibration targets (Palomer Ch.6 §4.1.1, §4.1.3),
/// besides the laser-stripe images of laser_image.h, with the same sensor conventions (EMVA-1288 style).
///
/// Image formation, per pixel (u, v) (centres at integer coordinates, pinhole.h):
///  - the rays of the four pixel corners (u ± ½, v ± ½) leave the camera as the bare pinhole's rays in air
///    (`through_port == false`: step 1's in-air camera) or through the camera port into the outside medium
///    (`RefractiveCamera::PixelToWaterRay`: water, or air when config.in_air), and are traced in the scene;
///  - when all four hit the same chessboard, its albedo is averaged over `supersample`² points of the
///    pixel, their board coordinates p_T bilinear in the corners' (the box filter of the pixel's area: edges
///    anti-aliased exactly up to the curvature of the pixel-to-board map over one pixel); otherwise the
///    mean of the four corners' albedos (a miss is black, a non-board object its material reflectance);
///  - electrons e = white_e·ρ̄·e^{−c·R} (R the mean outside path length, c = water.attenuation_c_per_m in
///    water, 0 in air), then the optics' Gaussian PSF of σ = imaging.optics_blur_px (separable, discretely
///    normalised), then the readout: shot noise N(e, e) (the normal limit of Poisson, its relative error at
///    the ≥ 100 e of these images is < 1 %) plus read noise N(0, read_noise_e²), drawn as their sum
///    N(e, e + read_noise_e²) (one draw per pixel), clipping at full_well_e, ADC
///    DN = round(e·(2^bits − 1)/full_well_e) (imaging.noise == false: no noise and no rounding).
/// Randomness: Rng(seed, StreamId("laser.calib_image"), image_index), one draw per pixel in row order.
/// Speed (the same image, not an approximation): when the scene holds the boards and nothing else, only the
/// pixel corners inside the box of the boards' projected outlines (+ 2 px) are traced (the others miss: e = 0);
/// a pixel whose four corners lie in one square, or beyond one side of the squares in the uniform margin,
/// takes that albedo without sub-samples (every sub-sample is a convex combination of the corners, inside
/// that convex region).
/// Frames: scene in W, camera optical frame C at X_WC, board frame T (scenes/calib_target.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "render/ray_scene.h"
#include "scenes/calib_target.h"
#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {

/// Ambient illumination and sampling of a passive image.
struct PassiveImaging {
  double white_e = 12000.0;        ///< electrons of an albedo-1 surface at zero range (ambient light × exposure)
  int supersample = 16;            ///< per axis, per pixel on a board across an edge (the corners converge: 4 did not)
  bool through_port = true;        ///< false: the bare pinhole in air (step 1)
  int threads = 1;                 ///< for the ray tracing (the image is identical at any count)
  bool region_of_interest = true;  ///< trace only the boards' box (above); false: every pixel corner
  bool uniform_pixels = true;      ///< one-square and margin pixels without sub-samples; false: all sub-sampled
};

/// The pixels a passive image traces (PassiveImaging::region_of_interest): [u0, u1) × [v0, v1), pixel corners
/// (i − ½, j − ½) for i in [u0, u1), j in [v0, v1); the whole image when the scene holds other objects or an
/// outline is not projectable.
struct PassiveRegion {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
};
PassiveRegion PassiveRegionOfInterest(const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                                      std::span<const scenes::PlacedChessboard> boards, const Eigen::Isometry3d& X_WC,
                                      bool through_port);

/// The passive image of the scene with the given boards (the albedo pattern of each board's object).
LaserImage RenderPassiveImage(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                              const render::RayScene& scene, std::span<const scenes::PlacedChessboard> boards,
                              const Eigen::Isometry3d& X_WC, const PassiveImaging& imaging, std::uint64_t seed,
                              std::uint64_t image_index);

/// The true pixels of a board's inner corners (ChessboardCorners_T order): the pinhole's projection
/// (`through_port == false`) or the port's exact projection (RefractiveCamera::Project); `in_image` false for
/// a corner outside the sensor or not projectable.
struct ProjectedCorners {
  std::vector<Eigen::Vector2d> uv_px;
  std::vector<bool> in_image;
  bool all_in_image = false;
};
ProjectedCorners ProjectChessboardCorners(const optics::LaserScannerOptics& optics,
                                          const scenes::PlacedChessboard& board, const Eigen::Isometry3d& X_WC,
                                          bool through_port);

/// One stripe detection on a projection plane (calibration steps 2 and 4).
struct StripePoint {
  double step = 0.0;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  ///< detected (column, row)
  Eigen::Vector3d P_C = Eigen::Vector3d::Zero();    ///< the camera's outside ray of uv_px ∩ the plane, frame C
};

/// Stripe points from rendered laser images of a projection plane (Palomer Ch.6 §4.1.2, §4.1.4, Fig 6): per
/// mirror step, the laser image of `scene` (RenderStep, as a band: the same detections), then every
/// `row_stride`-th row's peak (config.triangulation's detector and threshold) and the camera ray of that
/// pixel (RefractiveCamera::PixelToWaterRay: through the port into the outside medium) intersected with the
/// plane `plane_C` (frame C; a lab locates it with a chessboard beside the laser area). Image k of the
/// list has index first_image_index + k (its noise stream).
std::vector<StripePoint> StripePointsOnPlane(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                                             const Eigen::Isometry3d& X_WC, const optics::Plane3& plane_C,
                                             std::span<const double> steps, std::uint64_t seed,
                                             std::uint64_t first_image_index, int row_stride);

}  // namespace seatwin::sensors::laser
