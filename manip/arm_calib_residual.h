#pragma once
/// @file
/// The visual check of the scanner–arm calibration (Palomer Ch.6 §4.2, Fig 10): the laser scanner scans the
/// arm; its points, placed in the arm base {Ab} with a calibration (t4, t6 of manip/arm_calib.h), are compared
/// with the arm model's surfaces at the same joints. With the true calibration what remains is the scanner's own
/// error; with an estimate, that plus the calibration's; with the design values, the mount errors.
///
/// The scan is the scanner's full model (sensors/laser/laser_scan.h: stripe images, detection, triangulation)
/// of the arm's link meshes (arm_scene.h's ShapeMesh, posed by the forward kinematics). RunScan takes a
/// render::RayScene, so the arm is built into one for the configuration, expressed in the scanner's true frame S
/// (the scan's W = S, X_WC = identity): the scanner's points are then its measurements in S.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "manip/arm_calib.h"
#include "optics/laser_scanner_config.h"
#include "optics/triangulation.h"
#include "scenes/scene.h"

namespace seatwin::manip {

/// The arm's link shapes (chain Ab → Aee) as one scene, each link one object, vertices in frame F at X_FAb.
scenes::Scene ArmModelScene(const ArmKinematics& arm, const JointVector& q_arm, const Eigen::Isometry3d& X_FAb,
                            int segments = 24);

/// The scanner's points of the arm (returns on the arm's objects only), in S, for one configuration with the
/// true calibration `truth`. @pre sheets = sensors::laser::CalibrateScan(config, optics)
std::vector<Eigen::Vector3d> ScanArmInScannerFrame(const optics::LaserScannerConfig& config,
                                                   const optics::LaserScannerOptics& optics,
                                                   const std::vector<optics::StepSheet>& sheets,
                                                   const ScannerArmChains& chains, const ScannerArmTransforms& truth,
                                                   const JointVector& q_arm, const JointVector& q_pan_tilt,
                                                   std::uint64_t seed);

/// Fig 10's residual map: per point, the distance of X_Ab,S(calibration) p_S to the arm model's surface.
struct ArmScanResidual {
  std::vector<Eigen::Vector3d> p_Ab;  ///< the points in Ab
  std::vector<double> distance_m;     ///< to the nearest model surface
  double rms_m = 0.0, max_m = 0.0;
};
ArmScanResidual ArmScanResiduals(const std::vector<Eigen::Vector3d>& points_S, const ScannerArmChains& chains,
                                 const ScannerArmTransforms& calibration, const JointVector& q_arm,
                                 const JointVector& q_pan_tilt);

}  // namespace seatwin::manip
