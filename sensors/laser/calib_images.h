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
///    the ≥ 100 e of these images is < 1 %), read noise N(0, read_noise_e²), clipping at full_well_e, ADC
///    DN = round(e·(2^bits − 1)/full_well_e) (imaging.noise == false: no noise and no rounding).
/// Randomness: Rng(seed, StreamId("laser.calib_image"), image_index), drawn pixel by pixel in row order.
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
  double white_e = 12000.0;  ///< electrons of an albedo-1 surface at zero range (ambient light × exposure)
  int supersample = 4;       ///< per axis, per pixel fully on one board
  bool through_port = true;  ///< false: the bare pinhole in air (step 1)
  int threads = 1;           ///< for the ray tracing (the image is identical at any count)
};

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
