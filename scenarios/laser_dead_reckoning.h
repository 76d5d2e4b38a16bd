#pragma once
/// @file
/// Dead reckoning and its map for a run whose mapping sensor is the laser scanner (issue 19): the estimators
/// of scenarios/estimators.h take pings only, so without a multibeam they give no trajectory. Until they take
/// the laser records (the seam of docs/scenarios.md, "tank_pipe_laser_slam"), this evaluates the run as
/// written: the DR filter (slam/dr_ekf.h, configured from calib/nominal.json as the estimators configure it)
/// fed the AHRS, depth and DVL records in the estimators' merge order (time, then kind), its pose at each
/// laser image's time stamp t_k from a copy of the filter predicted to t_k (so the filter itself only sees the
/// navigation records), and each scan cloud's points placed with it:
///     p_W = (X_WB^DR(t_k) ⊕ X_BS) · p_C                (X_BS the nominal mount, calib/nominal.json)
/// Scored as the multibeam runs' DR is (eval/metrics.h): `dr.ate_rmse_m`, RPE over the image times,
/// `dr.cells` on the laser grid (`kLaserCellM`, below; `dr.cells_0.5m` on the multibeam runs' grid),
/// `dr.map_to_truth_*`; est/dr.tum and est/dr_map.ply (submap = scan index).
///
/// And the laser SLAM (slam/laser_slam.h, configured by `LaserSlamConfigFrom` from the run's `slam:` section): a second
/// copy of the filter, fed the same records, gives its output at every image (`OnPing`: the displacement since the
/// previous image, Eq (3)–(4)); each scan is one submap
/// (`LaserSlam::AddHold`), its steps the scan's images after the filter's initialisation, a scan of fewer than 1000
/// points joined to the next. The pose at image k is its submap's correction applied to the DR, X_WB,k' = X_WI' ⊕
/// (⊖X_WI ⊕ X_WB,k) (`PoseSlam::CorrectedPose`; images after the last submap take the last one), and the SLAM map is
/// the same points placed with X_WB,k' (the DR map's point set, so #Cells compares like with like): `slam.*` as `dr.*`,
/// `slam.submaps`, `slam.registrations_accepted`; est/slam.tum and est/slam_map.ply. Every scan is a submap, the holds'
/// and the transits' (motion compensated per image by the DR); the estimator reads no truth.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "render/ray_scene.h"
#include "sensors/nav/dvl.h"
#include "sim/records.h"
#include "sim/run_directory.h"
#include "slam/laser_slam.h"

namespace seatwin::scenarios {

/// Every registration of the laser SLAM with its outcome and its error against truth (written by
/// `EvaluateLaserDeadReckoning` beside eval/registration_errors.csv, which holds those that reached the χ² test).
inline constexpr const char* kLaserRegistrationsCsv = "eval/laser_registrations.csv";

struct SlamSection;

/// The #Cells grid of the laser maps (m): the code of the multibeam runs' #Cells (eval::ConsistencyOptions::cell_3d_m,
/// 0.5 m there, thesis Ch.2 §5) with a 0.05 m cell. Why smaller: the thesis's tank maps occupy 6232 (DR) and 5062
/// (SLAM) cells (Ch.7 §7.2.2), more than the whole 16 × 8 × 5 m CIRS tank holds at 0.5 m (5120), so its grid was
/// finer; at 0.05 m the DR maps of our short tank run occupy 6557–6753 cells (seeds 19, 1), the thesis's count, at
/// 0.1 m 1777–1796. (And 0.5 m is 2.5 pipe diameters: no registration of a ~0.1 m drift changes the count.) The
/// 0.5 m count is kept as `name.cells_0.5m`.
inline constexpr double kLaserCellM = 0.05;

/// #Cells of `map` on a 3D grid of `cell_m` (eval::EvaluateConsistencyFast, on `threads` threads); 0 when empty.
int LaserMapCells(const sim::MapCloud& map, double cell_m, int threads);

/// A laser run's `name.cells` on the laser grid (`kLaserCellM`), the 0.5 m count that eval::MapMetrics wrote there kept
/// as `name.cells_0.5m` (what `seatwin run` and `seatwin eval` both write). @pre metrics holds `name.cells`.
void LaserCellMetrics(const std::string& name, const sim::MapCloud& map, int threads,
                      std::map<std::string, double>* metrics);

/// The laser SLAM's configuration from a scenario's `slam:` section: `LaserSlamConfig::Recommended()` with one
/// registration per new submap, against the newest overlapping one (consecutive scans overlap by 0.7–0.99 here;
/// older pairs rarely converge and cost most of the time) and pICP cut at 30 iterations (an accepted registration
/// converges in ~5) and counted as settled when its last 5 steps each moved < 5 mm and < 0.11° (`settle_window`: the
/// hold pairs' association sets chatter a few mm around the optimum), each submap's points as their 3 cm means
/// (`voxel_m`), pICP for the translation alone with the navigation's relative attitude kept (`estimate_rotation`
/// false, and so no coarse stage: its rotation would replace the navigation's) and Geman–McClure weights of scale 1 cm
/// (`robust_scale_m`; docs/laser_slam.md "Means, translation, Geman–McClure"), then the section's keys that the laser
/// SLAM has: overlap_fraction, gate_probability (the χ² test of the EKF update), drift_sigma_fraction,
/// augmentation_noise_scale, registration_covariance_scale, update_roll_pitch, degenerate_policy,
/// picp.{degeneracy_ratio, max_iterations, point_to_point_min_sigma_m, robust_scale_m, estimate_rotation},
/// blend_corrections (the per-image trajectory); chain_heading acts through `ApplyNavigationBelief`. The multibeam-only
/// keys (submap sizes,
/// min_index_gap, navigation_floor, frame_anchor, direction_gate, backend, estimate_roll_bias) do not
/// apply: every scan is a submap, every registration is made by slam::LaserSlam and the back end is its EKF.
slam::LaserSlamConfig LaserSlamConfigFrom(const SlamSection& section);

/// The DVL's horizontal velocity bias (1σ per body axis, m/s) from its datasheet figure per beam: the Janus
/// least-squares velocity from four beams at α from vertical, 90° apart in azimuth, has Var(v_x) = Var(v_y) =
/// σ_beam² / (Σ_i sin²α cos²ψ_i) = σ_beam² / (2 sin²α), so σ_b = σ_beam / (√2 sin α) (2 mm/s for the tank's 1.4 mm/s
/// at 30°).
double DvlHorizontalBiasSigma(const sensors::nav::DvlConfig& dvl);

/// The vehicle's belief in its DVL's horizontal velocity bias (1σ per body axis, m/s): `noise.dvl.velocity_bias_mps`
/// of the run's calib/nominal.json (written by the DVL's belief, sensors/sensor_io.cpp, as `DvlHorizontalBiasSigma` of
/// the datasheet figure the vehicle believes); 0 (no bias modelled) without the file or the key. Never the scenario's
/// truth DVL settings. @throws sim::InputError when the file is malformed or the figure is negative.
double VelocityBiasBelief(const std::filesystem::path& run_dir);

/// What the vehicle believes of its navigation (the run's calib/nominal.json; nothing changed without the file), set in
/// a laser SLAM configuration: `velocity_bias_sigma_mps` = `VelocityBiasBelief(run_dir)` (the DR filter does not model
/// the bias); the AHRS roll/pitch bias as `slam.attitude_bias_sigma_rad`, a considered parameter of the reported
/// covariance; with `chain_heading`, `slam.heading_random_walk_rad_per_sqrt_s` from noise.ahrs (0 without): the
/// submaps' headings chained from the first one's, whose prior carries the heading bias (slam/pose_slam.h "Chained
/// heading"), as in the multibeam SLAM (scenarios/online_estimator.cpp). Without the chain every submap's heading is
/// absolute with the AHRS's averaged white noise (≈ 0.04°), and translation-only registrations then "observe" the
/// common heading bias that they cannot (the SLAM's heading σ fell from 0.57° to 0.047° at the first registration,
/// NEES ≈ 750 at the tank's seed 1). @throws sim::InputError when the file is malformed or a figure is negative.
void ApplyNavigationBelief(const std::filesystem::path& run_dir, bool chain_heading, slam::LaserSlamConfig* config);

/// `LaserSlamConfigFrom` of the run's scenario.resolved.yaml (the defaults of `SlamSection` without one), with
/// `ApplyNavigationBelief(run_dir, slam.chain_heading)`; nothing when its `slam: enabled` is false. @throws
/// sim::InputError when a file or the configuration is invalid.
std::optional<slam::LaserSlamConfig> LaserSlamConfigOfRun(const std::filesystem::path& run_dir);

/// The DR pose of B at each laser image and the scans placed with it.
struct LaserDeadReckoning {
  std::vector<sim::TrajectorySample> dr;    ///< one per laser image after the filter's initialisation
  sim::MapCloud dr_map;                     ///< the clouds' points in W, submap_id = scan index
  std::vector<sim::TrajectorySample> slam;  ///< the laser SLAM's pose of B at the same images (empty: no submap)
  sim::MapCloud slam_map;                   ///< the same points placed with the SLAM poses, submap_id = scan index
  std::size_t slam_submaps = 0, slam_registrations_accepted = 0;
  /// per submap: the time of its central image (frame I = B there), its DR and SLAM poses and covariances
  std::vector<sim::SubmapEstimate> submap_estimates;
  std::vector<sim::Matrix6d> submap_P_dr;
  std::vector<slam::LaserRegistrationRecord> registrations;  ///< every registration the SLAM made, in order
  std::optional<slam::LaserSlamConfig> slam_config;          ///< the configuration the SLAM ran with (none: no SLAM)
};

/// The DR of the run in `run_dir` (its calib/, sensors/ and laser scan clouds as written; a run being
/// written is read from its partial folder). Empty when the run has no laser stripes.
/// @throws sim::InputError when a file is malformed (or the DR configuration is invalid).
/// The SLAM runs with `LaserSlamConfigOfRun(run_dir)`.
LaserDeadReckoning RunLaserDeadReckoning(const std::filesystem::path& run_dir);
/// The same with the SLAM's configuration given (none: DR only), the scan clouds read from `scans_dir` (empty: the
/// run's `kLaserScansDir`; `seatwin slam` passes the clouds it triangulated again, as a dataset imported from a bag
/// has none; no folder: no clouds). @pre config->Validate() is empty.
LaserDeadReckoning RunLaserDeadReckoning(const std::filesystem::path& run_dir,
                                         const std::optional<slam::LaserSlamConfig>& config,
                                         const std::filesystem::path& scans_dir = {});

/// `kLaserRegistrationsCsv`: per registration (`dr.registrations`) the overlap, the coarse stage (success, used,
/// its error), how pICP ended (termination, iterations, the last iteration's associations, degenerate directions),
/// the outcome (`slam::RegistrationOutcome` as a number), dof and NIS, the errors of the guess q0 and of q̂ against
/// q_true = ⊖X_true(I_ref) ⊕ X_true(I_new) (`truth` interpolated at the submaps' central images; m and deg) and
/// q̂'s NEES against pICP's own covariance on all six rows. NaN where the truth does not cover a frame.
std::string LaserRegistrationsCsv(const LaserDeadReckoning& dr, const std::vector<sim::TrajectorySample>& truth);

/// `RunLaserDeadReckoning`, scored against `truth` (and the true surface of `scene` when given) into `metrics`,
/// est/dr.tum and est/dr_map.ply written into `run` and listed in `streams`; nothing without laser stripes.
void EvaluateLaserDeadReckoning(const sim::RunDirectory& run, const std::vector<sim::TrajectorySample>& truth,
                                const render::RayScene* scene, int threads, std::vector<std::string>* streams,
                                std::map<std::string, double>* metrics);

}  // namespace seatwin::scenarios
