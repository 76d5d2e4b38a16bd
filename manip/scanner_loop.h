#pragma once
/// @file
/// The laser scanner in the manipulation loop (issue 21; thesis Ch.6 §3.2, §5.2): the scanner on the pan-and-tilt
/// on the gantry head takes its images back to back while the arm moves, each formed by the scanner's own image
/// model and peak detector (sensors/laser/laser_stripes.h, `LaserStripeModel::Sample`) against the posed scene —
/// so the scanner sees the arm — and triangulated with the scanner's description (optics/stripe_cloud.h).
///
/// Image k is taken at t_k = k / camera_rate_hz, mirror step steps[k mod n] (the scanner's scan pattern), from
/// the optical frame's TRUE pose X_WO(t_k) (the arm and the pan-and-tilt at t_k); its points are placed with the
/// BELIEVED pose (from the kinematics the arm believes, at the joints as read: identical unless a calibration
/// error or encoder noise is set) and
///   0. points nearer than min_range_m dropped, and those nearer than near_range_m whose peak is dimmer than
///      near_min_peak_dn (the light curtain);
///   1. the arm's own points dropped by its model (RemoveArmPoints, at the read q(t_k));
///   2. the rest inserted as rays from the believed optical centre (OccupancyMap::InsertScan);
/// and after each batch of images the arm's volume is cleared (ClearArmVolume), so the map never holds the arm.
/// Frames: W world (z up in the manipulator's tank), O the scanner's optical frame = the laser camera's C
/// (z forward, x right, y down). Randomness: image k draws from Rng(seed, "laser.image", k) only.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "manip/arm_scene.h"
#include "manip/kinematics.h"
#include "manip/occupancy_map.h"
#include "optics/laser_scanner_config.h"
#include "optics/stripe_cloud.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/rng.h"

namespace seatwin::manip {

struct ScannerLoopConfig {
  optics::LaserScannerConfig laser;  ///< default: ManipulatorScannerConfig()
  double arm_margin_m = 0.03;        ///< points within this of a link shape are the arm's own
  double max_range_m = 4.0;          ///< points farther than this carve free space only
  /// points closer than this are dropped (the scanner's minimum working range: nearer, the detector's peaks
  /// are mostly the light curtain, and what lies there is the arm's root)
  double min_range_m = 0.5;
  double column_sigma_px = 0.2;  ///< the detector's assumed column 1σ (the triangulator's covariance)
  /// points nearer than near_range_m whose peak is below near_min_peak_dn are dropped: the sheet's light curtain
  /// (its single scatter in the water in front of the camera, sensors/laser/laser_image.h) lies on the laser plane,
  /// so where a row has no brighter surface stripe the detector's peak is the curtain's and triangulates to a point
  /// in open water. Measured (short scenario, seed 1, 4 x 4 binning): curtain peaks <= 190 DN, all nearer than
  /// 0.95 m; surface peaks at 0.7-1.1 m >= 260 DN at their 1st percentile. 0: off.
  /// near_min_peak_dn is stated for the pixel of ManipulatorScannerConfig (4 x 4 binning); the loop scales it with
  /// the configured pixel's etendue (NearMinPeakDn: a binned pixel sums f^2 pixels' light, so the curtain's and the
  /// surfaces' peaks below saturation rise by (f / 4)^2 together; 8 x 8 binning: x 4).
  double near_range_m = 1.0;
  double near_min_peak_dn = 0.0;
};

/// The curtain threshold at config.laser's pixel:
///   DN_min = near_min_peak_dn * e_px / e_px,ref   (e_px: imaging.pixel_etendue_m2_sr; ref: ManipulatorScannerConfig)
/// the peaks' signal electrons are proportional to the pixel's etendue (the same gain and full well).
double NearMinPeakDn(const ScannerLoopConfig& config);

/// The vehicle scanner binned 4 × 4, 256 fan rays, every 50th mirror step (56 a scan) at 50 Hz: 1.1 s a scan.
optics::LaserScannerConfig ManipulatorScannerConfig();

/// The state of the scanner's carrier at an image's time: the arm's joints and the optical frame's pose, true
/// and believed.
struct ScannerState {
  JointVector q_arm;
  JointVector q_arm_belief;  ///< the arm's joints as read (its own points, its volume); empty: q_arm
  Eigen::Isometry3d X_WO_true = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WO_belief = Eigen::Isometry3d::Identity();
};

struct ScanBatchStats {
  int images = 0;
  std::size_t detections = 0;   ///< stripe pixels found
  std::size_t short_range = 0;  ///< triangulated nearer than min_range_m (dropped)
  std::size_t dim_near = 0;     ///< nearer than near_range_m with a peak below near_min_peak_dn (dropped)
  std::size_t arm_points = 0;   ///< of the rest, dropped as the arm's
  std::size_t inserted = 0;     ///< inserted into the map
};

class ScannerLoop {
 public:
  /// `triangulator`: one built by MakeTriangulator for this config.laser and config.column_sigma_px, to share between
  /// loops (it calibrates the scan's sheets, a constant of the scanner: ~1 s of CPU for ManipulatorScannerConfig, 5 %
  /// of a short episode; a bench running many episodes builds it once); null: built here. Either gives the same
  /// points (the calibration is deterministic).
  /// @throws sim::InputError when config.laser does not validate (key_prefix names it)
  ScannerLoop(const ScannerLoopConfig& config, std::uint64_t seed, const std::string& key_prefix,
              std::shared_ptr<const optics::StripeTriangulator> triangulator = nullptr);

  /// The triangulator of config.laser with the detector's column σ (config.column_sigma_px).
  /// @throws sim::InputError when config.laser does not validate (key_prefix names it)
  static std::shared_ptr<const optics::StripeTriangulator> MakeTriangulator(const ScannerLoopConfig& config,
                                                                            const std::string& key_prefix);

  /// Takes every image due in (t_done, t_s] (t_done: the last call's t_s, initially −∞: image 0 at t = 0),
  /// posing `scene`'s arm at each image's q_arm, and maps their points (file header); then clears the arm's
  /// volume at `state_at(t_s)`. Returns the batch's counts.
  ScanBatchStats ScanUntil(double t_s, const std::function<ScannerState(double t_s)>& state_at, ArmScene* scene,
                           OccupancyMap* map, const ArmKinematics& arm_belief, const Eigen::Isometry3d& X_WB_belief);

  std::uint64_t images_taken() const { return next_image_; }
  double camera_rate_hz() const { return model_.config().scan.camera_rate_hz; }
  /// Seconds of one full scan (the mirror's steps once).
  double scan_period_s() const { return static_cast<double>(model_.steps().size()) / camera_rate_hz(); }

 private:
  ScannerLoopConfig config_;
  double near_min_peak_dn_;  ///< NearMinPeakDn(config_)
  std::uint64_t seed_;
  sensors::laser::LaserStripeModel model_;
  std::shared_ptr<const optics::StripeTriangulator> triangulator_;
  std::uint64_t next_image_ = 0;
};

/// Joint readings (encoders): every reading is q_read,j = q_j + n_j, n_j ~ N(0, σ_j²) independent and white
/// (quantisation and read-out noise; no bias, no backlash). σ_j = sigma_m for a prismatic joint, sigma_rad for a
/// revolute one (docs/manipulation.md, "Joint readings", states the grade).
JointVector EncoderSigmas(const ArmKinematics& chain, double sigma_m, double sigma_rad);

/// q + n, n_j = σ_j · N(0, 1) drawn from *rng in joint order. @pre sigma.size() == q.size()
JointVector ReadJoints(const JointVector& q, const JointVector& sigma, sim::Rng* rng);

/// The points of `points_W` outside every link shape grown by margin_m at q (the arm's own returns removed).
std::vector<Eigen::Vector3d> RemoveArmPoints(const std::vector<Eigen::Vector3d>& points_W, const ArmKinematics& arm,
                                             const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m);

}  // namespace seatwin::manip
