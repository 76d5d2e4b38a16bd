#pragma once
/// @file
/// The dead-reckoning EKF of Ch.2 §2.1 (Eq (1)–(6)): constant-velocity prediction, asynchronous AHRS, DVL
/// and pressure-depth updates, and at every multibeam ping the displacement o_k = N(ô_k, P_ok) with the reset
/// of the stored position (x_mb, y_mb).
///
/// Feed it records one by one in time order (`Update(...)`, `OnPing(...)`); each first predicts the state to
/// the record's time. It reads only measurements and the nominal calibration (never truth). The state layout
/// and the models are in `slam/dr_models.h`.
///
/// Frames: W the dead-reckoning base frame (NED; its x–y origin is wherever the filter was initialised),
/// B the body (FRD), S a sensor frame mounted at the nominal X_BS.

#include <cstdint>
#include <string>

#include "sim/pose.h"
#include "sim/records.h"
#include "sim/time.h"
#include "slam/dr_models.h"

namespace seatwin::slam {

/// Configuration of the dead-reckoning filter.
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | sigma_lin_accel | m/s/√s | 0.02 | random-walk density of ν (process noise) |
/// | sigma_ang_accel | rad/s/√s | 0.005 | random-walk density of ω |
/// | max_step_s | s | 0.01 | longest prediction sub-step |
/// | X_B_dvl, X_B_ahrs, X_B_depth | m, rad | 0 | nominal mounts (pose of S in B) |
/// | sigma_dvl_mps | m/s | 0.01 | DVL velocity 1σ per axis |
/// | sigma_ahrs_rpy_rad | rad | (0.005, 0.005, 0.02) | AHRS roll, pitch, yaw 1σ |
/// | sigma_ahrs_rate_radps | rad/s | 0.002 | AHRS rate 1σ; ≤ 0 disables the rate update |
/// | sigma_depth_m | m | 0.02 | depth 1σ |
/// | attitude_bias_sigma_rad | rad | (0, 0) | roll and pitch bias 1σ of the AHRS, added to the ping pose P_X_WB; see below |
/// | heading_bias_sigma_rad, heading_random_walk_rad_per_sqrt_s | rad, rad/√s | 0, 0 | AHRS heading bias and random walk, added to P_X_WB (below) |
/// | initial_sigma_* | | | prior 1σ at auto-initialisation |
/// | dvl_gate_chi2 | – | 0 | reject DVL innovations with NIS above this (0 = never) |
struct DrConfig {
  Eigen::Vector3d sigma_lin_accel = Eigen::Vector3d::Constant(0.02);
  Eigen::Vector3d sigma_ang_accel = Eigen::Vector3d::Constant(0.005);
  double max_step_s = 0.01;
  sim::PoseVec X_B_dvl = sim::PoseVec::Zero();
  sim::PoseVec X_B_ahrs = sim::PoseVec::Zero();
  sim::PoseVec X_B_depth = sim::PoseVec::Zero();
  Eigen::Vector3d sigma_dvl_mps = Eigen::Vector3d::Constant(0.01);
  Eigen::Vector3d sigma_ahrs_rpy_rad = Eigen::Vector3d(0.005, 0.005, 0.02);
  Eigen::Vector3d sigma_ahrs_rate_radps = Eigen::Vector3d::Constant(0.002);
  double sigma_depth_m = 0.02;
  /// The filter treats the AHRS attitude error as white and averages it, so its roll and pitch 1σ falls far
  /// below the sensor's; an AHRS's constant bias cannot be averaged away (issue 22: SLAM's pitch NEES alone
  /// was 56 on pockmarks_survey_short, a 0.1° bias against a claimed 0.017°). OnPing adds this σ² to the
  /// roll and pitch variances of the absolute pose P_X_WB (the filter's error is its white-noise average,
  /// which P models, plus the bias, independent of it; DrConfigFromCalibration: see there). P_o is left as it is: a
  /// constant bias is common to every ping of a submap and cancels in its frame I (p_I = R_mpᵀ R_k p: the cloud is
  /// unchanged to first order), so it must not widen the points' covariances (Eq (17)–(18)); it moves only the frame,
  /// which X_WI's covariance carries. Zero: off.
  Eigen::Vector2d attitude_bias_sigma_rad = Eigen::Vector2d::Zero();
  /// The AHRS heading error is a constant bias plus a random walk w(t) (sensors/nav/ahrs.h), neither of
  /// which the filter can average: OnPing adds to the heading variance of P_X_WB
  /// heading_bias_sigma_rad² + heading_random_walk_rad_per_sqrt_s²·(t − t_init) (t_init the first AHRS
  /// sample). P_o's heading is left as it is (the chained SLAM heading adds the random walk between submaps
  /// itself, slam/pose_slam.h). Zero: off.
  double heading_bias_sigma_rad = 0.0;
  double heading_random_walk_rad_per_sqrt_s = 0.0;
  Eigen::Vector2d initial_xy_m = Eigen::Vector2d::Zero();  ///< x–y of the vehicle at auto-initialisation
  double initial_sigma_xy_m = 0.0;
  double initial_sigma_velocity_mps = 0.5;
  double initial_sigma_rate_radps = 0.05;
  double initial_sigma_z_m = 1.0;  ///< used until the first depth update
  double dvl_gate_chi2 = 0.0;

  /// Empty when valid, otherwise what is wrong (for a sim::InputError at the caller).
  std::string Validate() const;
};

/// Builds a config from the nominal calibration (calib/nominal.json). Mount keys in `X_BS`: "dvl", "ahrs",
/// "depth" (or "pressure"). Noise keys (all optional, otherwise the defaults above):
/// noise["dvl"]["velocity_mps"], noise["ahrs"]["roll_rad"|"pitch_rad"|"yaw_rad"|"rate_radps"],
/// noise["depth"]["depth_m"] (or noise["pressure"]["depth_m"]). With `honest_attitude` (off by default; the multibeam
/// run's estimator turns it on) also the AHRS errors the filter cannot average, added to the ping pose's attitude
/// variance: roll and pitch bias noise["ahrs"]["roll_pitch_bias_rad"] (else the roll_rad / pitch_rad grade, white and
/// bias together: an upper bound), heading bias noise["ahrs"]["heading_bias_rad"] (else yaw_rad) with the random walk
/// noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"].
DrConfig DrConfigFromCalibration(const sim::NominalCalibration& calib, DrConfig base = {},
                                 bool honest_attitude = false);

/// Outcome of one asynchronous update.
struct DrUpdateResult {
  bool applied = false;  ///< false when gated, invalid, before initialisation, or out of order
  double nis = 0.0;      ///< normalised innovation squared (0 when not applied)
};

/// What the filter hands to the submap builder at a ping (Ch.2 Eq (3)–(4)).
struct PingDisplacement {
  sim::TimeNs t_ns = 0;
  std::uint64_t ping_index = 0;
  sim::Vector6d o = sim::Vector6d::Zero();  ///< [Δx Δy z φ θ ψ]: Δ since the previous ping, rest absolute
  sim::Matrix6d P_o = sim::Matrix6d::Zero();
  sim::PoseVec X_WB = sim::PoseVec::Zero();  ///< DR pose of B in W at the ping
  sim::Matrix6d P_X_WB = sim::Matrix6d::Zero();
};

/// The filter. Not thread-safe; one per vehicle.
class DeadReckoningEkf {
 public:
  /// @pre config.Validate() is empty.
  explicit DeadReckoningEkf(const DrConfig& config);

  /// Explicit initialisation (state and covariance at t). x_mb, y_mb are set to x, y.
  void Initialize(sim::TimeNs t_ns, const DrState& x, const DrMatrix& P);

  /// True after `Initialize` or after the first AHRS sample (auto-initialisation: attitude and rates from
  /// the AHRS, x–y = config.initial_xy_m, z = 0 with initial_sigma_z_m, ν = 0).
  bool initialized() const { return initialized_; }

  /// Predicts to t (sub-steps ≤ max_step_s). Times at or before the current one leave the state unchanged.
  void PredictTo(sim::TimeNs t_ns);

  DrUpdateResult Update(const sim::DvlSample& s);   ///< invalid samples are skipped
  DrUpdateResult Update(const sim::AhrsSample& s);  ///< auto-initialises if needed
  DrUpdateResult Update(const sim::DepthSample& s);

  /// Predicts to the ping, computes o_k and P_ok (Eq (3)–(4)), then resets x_mb, y_mb (Eq (5)–(6)).
  /// @pre initialized()
  PingDisplacement OnPing(sim::TimeNs t_ns, std::uint64_t ping_index);
  PingDisplacement OnPing(const sim::MbesPing& ping) { return OnPing(ping.t_ns, ping.ping_index); }

  const DrState& state() const { return x_; }
  const DrMatrix& covariance() const { return P_; }
  sim::TimeNs time_ns() const { return t_ns_; }
  sim::PoseVec pose() const { return x_.head<6>(); }
  sim::Matrix6d pose_covariance() const { return P_.topLeftCorner<6, 6>(); }
  /// Measurements that arrived earlier than the filter time and were applied at the current time.
  std::int64_t out_of_order_count() const { return out_of_order_; }

 private:
  template <int M>
  DrUpdateResult ApplyUpdate(const Eigen::Matrix<double, M, 1>& innovation, const Eigen::Matrix<double, M, 14>& H,
                             const Eigen::Matrix<double, M, M>& R, double gate_chi2);
  bool Advance(sim::TimeNs t_ns);

  DrConfig config_;
  bool initialized_ = false;
  sim::TimeNs t_ns_ = 0;
  sim::TimeNs t_init_ns_ = 0;
  DrState x_ = DrState::Zero();
  DrMatrix P_ = DrMatrix::Zero();
  std::int64_t out_of_order_ = 0;
};

}  // namespace seatwin::slam
