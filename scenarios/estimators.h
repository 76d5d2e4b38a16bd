#pragma once
/// @file
/// The estimators of a run, fed only measurements and beliefs (a `sim::Dataset`: what `sim::LoadDataset`
/// reads from `sensors/` and `calib/`, never `truth/`). The same function serves `seatwin run` (in memory)
/// and `seatwin slam DATASET` (from files), so both give the same trajectory.
///
/// Pipeline (thesis Ch.2): all records merged in time order (by (t_ns, kind, index); scenarios/record_merge.h) →
/// dead-reckoning EKF (Ch.2 §2.1) → at each ping the displacement o_k → submaps (Ch.2 §2.2) → pose-based EKF SLAM over
/// the submap poses (Ch.2 §4) → per-ping poses and maps. A second DR filter also takes the USBL fixes ("usbl").

#include <array>
#include <cstdint>
#include <vector>

#include "sim/dataset.h"
#include "sim/records.h"
#include "slam/dr_ekf.h"
#include "slam/pose_slam.h"
#include "slam/submap.h"

namespace seatwin::scenarios {

/// The SLAM's back end over the submap poses: the thesis's pose-based EKF (Ch.2 §4, slam/pose_slam.h), or
/// the pose graph over the same submaps, augmentations and accepted registrations (slam/pose_graph.h).
enum class SlamBackend { kEkf, kGraph };

struct EstimatorConfig {
  slam::SubmapConfig submap;  ///< closing criteria (defaults: thesis Table 1, 2.5D)
  slam::PoseSlamConfig slam;  ///< pose-based EKF SLAM (defaults: thesis Table 1, 2.5D)
  bool run_slam = true;
  bool pan_tilt = false;      ///< one submap per sweep (3D scenarios)
  bool chain_heading = true;  ///< take the AHRS heading random walk of calib/nominal.json into the SLAM
  SlamBackend backend = SlamBackend::kEkf;
  bool estimate_roll_bias = false;  ///< kGraph: the multibeam roll bias in the graph (slam/pose_graph.h)
  /// with estimate_roll_bias: re-registrations with the estimated bias (slam::SolveRollBiasAlternating;
  /// 0 = one solve on the EKF's registrations)
  int roll_bias_rounds = 3;
  /// the per-ping SLAM trajectory blends the corrections of the two submaps whose centres bracket each ping
  /// (slam::BlendedCorrectedPose) instead of moving each submap's pings with its own correction alone
  bool blend_corrections = true;
  /// the multibeam's position in B, m (the OnlineEstimator sets it from calib/ X_BS["mbes"])
  Eigen::Vector3d mbes_p_BS_B_m = Eigen::Vector3d::Zero();
};

/// One corrected submap pose, for scoring (est/submaps.csv), and a map (sim/records.h).
using sim::MapCloud;
using sim::SubmapEstimate;

struct EstimatorOutputs {
  std::vector<sim::TrajectorySample> dr;         ///< per-ping dead-reckoning pose of B in W
  std::vector<sim::TrajectorySample> usbl;       ///< per-ping DR + USBL (empty without USBL fixes)
  std::vector<sim::TrajectorySample> slam;       ///< per-ping pose rebuilt from corrected submap poses
  std::vector<slam::Submap> submaps;             ///< as formed from dead reckoning
  std::vector<sim::PoseVec> slam_X_WI;           ///< corrected submap poses (index-aligned with submaps)
  std::vector<SubmapEstimate> submap_estimates;  ///< index-aligned with submaps
  std::vector<slam::RegistrationRecord> registrations;
  /// For evaluation (est/submaps.csv's last columns), index-aligned with submap_estimates: the ping_index of
  /// each submap's first and last ping, and the DR covariance of its pose (Submap::X_WI.cov).
  std::vector<std::array<std::uint64_t, 2>> submap_pings;
  std::vector<sim::Matrix6d> submap_P_dr;
  MapCloud dr_map;    ///< submap points placed with their DR poses
  MapCloud slam_map;  ///< the same points placed with the corrected poses
  int registrations_attempted = 0;
  int registrations_accepted = 0;
  double slam_roll_bias_rad = 0.0;        ///< the graph's multibeam roll bias b̂ (estimate_roll_bias), else 0
  double slam_roll_bias_sigma_rad = 0.0;  ///< its marginal σ from the last graph (0 when not computed)
  int slam_roll_bias_rounds = 0;  ///< re-registrations run (slam::SolveRollBiasAlternating), ≤ roll_bias_rounds
};

/// The corrected submap poses X_WI (index-aligned with the SLAM's submaps) and their 6 × 6 covariances.
struct CorrectedSubmaps {
  std::vector<sim::PoseVec> X_WI;
  std::vector<sim::Matrix6d> P;
  /// where each submap's cloud is placed in the map: X_WI (with the roll bias b̂, the cloud turned back by b̂
  /// ping by ping first, slam::RolledSubmap)
  std::vector<sim::PoseVec> X_WI_map;
  double roll_bias_rad = 0.0;
  double roll_bias_sigma_rad = 0.0;  ///< b̂'s marginal σ (the last graph's), 0 when not computed
  int roll_bias_rounds = 0;          ///< re-registrations run (0: one solve)
  /// with roll-bias rounds: the last re-run's registrations (what the graph used), else empty (the EKF's)
  std::vector<slam::RegistrationRecord> registrations;
};

/// What a finished SLAM gives the run, by back end: kEkf, the EKF's state (PoseSlam::poses, covariance);
/// kGraph, `slam::PoseGraphOf(slam)` solved once at the end from the DR poses (Ceres, Huber on the
/// registrations; slam/pose_graph.h), with its marginal covariances (the EKF's where Ceres could not compute
/// them). The registrations are the EKF's accepted ones (its χ² gate decided them): the back ends differ in
/// how the same constraints are combined, not in which. With `estimate_roll_bias` the graph also estimates
/// the multibeam roll bias b and the clouds are turned back by it before they are placed; with `roll_bias_rounds` > 0
/// it alternates b̂ with re-registrations of the clouds turned back by b̂ (slam::SolveRollBiasAlternating on `submaps`,
/// the ones `slam` ran on; then P and `registrations` are the last re-run's).
CorrectedSubmaps CorrectedSubmapsOf(const slam::PoseSlam& slam, const std::vector<slam::Submap>& submaps,
                                    const EstimatorConfig& config);

/// The estimator configuration of a scenario's `slam:` section (`pan_tilt`: one submap per sweep).
EstimatorConfig EstimatorConfigFrom(const struct SlamSection& section, bool pan_tilt);

/// The estimators on a whole dataset: an `OnlineEstimator` (scenarios/online_estimator.h) fed the dataset's
/// records, so `seatwin slam` and the online estimators of `seatwin run` are one implementation.
/// @throws sim::InputError for an invalid configuration (DR, submaps; USBL-aided with fixes; SLAM with submaps).
EstimatorOutputs RunEstimators(const sim::Dataset& data, const EstimatorConfig& config);

}  // namespace seatwin::scenarios
