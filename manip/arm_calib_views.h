#pragma once
/// @file
/// The data of the scanner–arm calibration (manip/arm_calib.h, Palomer Ch.6 §4.2): the marker board and its
/// design mount, the configurations of arm and pan-and-tilt at which the marker is in view, and the marker's
/// corners at them — exact (synthetic correspondences) or detected in the scanner camera's rendered passive
/// images (sensors/laser/calib_images.h through the port, optics/calib_camera_in_air.h's detector).
///
/// Frames as arm_calib.h ({Ab} = the gantry head, which is also the render world W of the images).
/// The images hold the arm's links (ArmModelScene: RenderPassiveImage takes a render::RayScene, so the arm is
/// built into one per configuration rather than posed in a render::PosedScene) and the marker, in water (no tank).
/// A configuration is planned only when the whole board (squares and white margin) is in the image and not hidden
/// by the arm at the planning values, and rendered only when that holds at the true calibration: the detector
/// needs the board whole (a partly hidden board is not found, at a high price in time).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "manip/arm_calib.h"
#include "optics/laser_scanner_config.h"
#include "scenes/calib_target.h"

namespace seatwin::manip {

/// The marker: 7 × 6 squares of 20 mm (6 × 5 inner corners), a 15 mm margin.
scenes::ChessboardTarget MarkerBoard();

/// The marker's design mount t3: the board beside the tool, its centre at (0.12, 0, −0.05) m in Aee (clear of
/// the tool's and wrist's silhouettes seen along the tool), its axes those of Aee (the board normal z_M along the
/// approach direction: the camera sees it looking along the tool).
Eigen::Isometry3d MarkerMountDesign(const scenes::ChessboardTarget& board);

/// How the configurations are drawn (Rng(seed, StreamId("manip.arm_calib_views"), candidate)): pan and tilt
/// uniform in ±max; the board centre on the camera ray of a pixel uniform within ±image_fraction of the half
/// image about the centre, at a range uniform in [range_min_m, range_max_m]; z_M along the line of sight,
/// turned about its two in-plane axes by up to ±board_tilt_max_rad and about its normal by ±board_roll_max_rad;
/// the arm's joints by IK (6-DoF pose, from `ik_seeds` seeds) to put the marker there at the planning values;
/// kept when the board is whole in sight (above) `edge_margin_px` inside the image.
struct MarkerViewPlanOptions {
  int views = 24;
  double pan_max_rad = 0.6;
  double tilt_max_rad = 0.45;
  double image_fraction = 0.45;
  double range_min_m = 0.45;
  double range_max_m = 0.75;
  double board_tilt_max_rad = 0.5;
  double board_roll_max_rad = 0.6;
  int ik_seeds = 6;
  double edge_margin_px = 12.0;  ///< every corner this far inside the image at the planning values
  int max_candidates = 400;
};

struct MarkerConfiguration {
  JointVector q_arm;       ///< the 6 arm joints (shoulder_yaw … flange_roll)
  JointVector q_pan_tilt;  ///< (pan, tilt)
};

/// Up to options.views configurations (fewer when max_candidates run out), in draw order.
std::vector<MarkerConfiguration> PlanMarkerViews(const ScannerArmChains& chains, const optics::RefractiveCamera& camera,
                                                 const scenes::ChessboardTarget& board,
                                                 const ScannerArmTransforms& planning,
                                                 const MarkerViewPlanOptions& options, std::uint64_t seed);

/// Exact correspondences under `truth` (RefractiveCamera::Project of every corner); configurations with a
/// corner outside the image are left out.
std::vector<MarkerObservation> SyntheticObservations(const ScannerArmChains& chains,
                                                     const optics::RefractiveCamera& camera,
                                                     const scenes::ChessboardTarget& board,
                                                     const ScannerArmTransforms& truth,
                                                     const std::vector<MarkerConfiguration>& configurations);

/// What the rendered views gave.
struct RenderedMarkerViews {
  std::vector<MarkerObservation> observations;  ///< the detected views, corners in ChessboardCorners_T order
  int rendered = 0;                             ///< images rendered (the board whole in view under truth)
  int arm_in_image = 0;        ///< of those, the images in which the origin of a link with a shape projects inside
  double corner_rms_px = 0.0;  ///< detected against the true projected corners
  double corner_max_px = 0.0;
};

/// Per configuration: the passive image (RenderPassiveImage through the port, default PassiveImaging, noise
/// stream image index = the configuration's index) of the board at X_Ab,M(truth) seen from X_Ab,S(truth); its inner
/// corners by DetectChessboardCorners; their labelling (OpenCV cannot tell a 180° turn or a mirrored view of
/// the grid) the one of the four nearest to the corners predicted at `reference` (the design values a user has).
RenderedMarkerViews RenderMarkerObservations(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics, const ScannerArmChains& chains,
                                             const scenes::ChessboardTarget& board, const ScannerArmTransforms& truth,
                                             const ScannerArmTransforms& reference,
                                             const std::vector<MarkerConfiguration>& configurations,
                                             std::uint64_t seed);

}  // namespace seatwin::manip
