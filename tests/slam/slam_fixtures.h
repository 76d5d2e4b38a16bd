#pragma once
/// @file
/// Synthetic fixtures for the SLAM-core tests: truth trajectories, navigation sensors generated from them,
/// an analytic seabed z = h(x, y) (NED depth, metres) and a multibeam that samples it. These are the test's
/// own truth generator; the SLAM code under test only ever sees the records.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <variant>
#include <vector>

#include "sim/pose.h"
#include "sim/records.h"
#include "sim/rng.h"
#include "slam/dr_ekf.h"
#include "slam/dr_models.h"
#include "slam/submap.h"

namespace seatwin::slam::test {

/// One truth sample: the 12 vehicle states [p η ν ω] (slam/dr_models.h layout, x_mb unused).
struct TruthSample {
  sim::TimeNs t_ns = 0;
  DrState x = DrState::Zero();
};

/// Body velocities as functions of time (for the manoeuvring truth): returns [u v w p q r].
using TwistProfile = std::function<sim::Vector6d(double t_s)>;

/// Truth by RK4 integration of ṗ = R(η)ν, η̇ = T(η)ω at step dt_s (1 ms default) with ν, ω from `twist`.
std::vector<TruthSample> IntegrateTruth(const sim::PoseVec& X_WB0, const TwistProfile& twist, double duration_s,
                                        double dt_s = 1e-3);

/// Truth drawn from the filter's own random-walk model (DrPredict steps of dt_s plus velocity increments
/// N(0, σ²·dt)), started from x0. Consistent with the EKF by construction (for NEES tests).
std::vector<TruthSample> RandomWalkTruth(const DrState& x0, const Eigen::Vector3d& sigma_lin,
                                         const Eigen::Vector3d& sigma_ang, double duration_s, double dt_s,
                                         sim::Rng& rng);

/// Sensor mounts and noise figures for generated navigation data.
struct NavSensorSpec {
  sim::PoseVec X_B_dvl = sim::PoseVec::Zero();
  sim::PoseVec X_B_ahrs = sim::PoseVec::Zero();
  sim::PoseVec X_B_depth = sim::PoseVec::Zero();
  double dvl_rate_hz = 5.0, ahrs_rate_hz = 20.0, depth_rate_hz = 10.0;
  Eigen::Vector3d sigma_dvl_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rate_radps = Eigen::Vector3d::Zero();
  double sigma_depth_m = 0.0;
};

using NavRecord = std::variant<sim::AhrsSample, sim::DvlSample, sim::DepthSample>;

/// Navigation records from the truth (nearest truth sample at each sensor tick), time-ordered; at equal
/// times AHRS first, then DVL, then depth.
std::vector<NavRecord> GenerateNav(const std::vector<TruthSample>& truth, const NavSensorSpec& spec,
                                   std::uint64_t seed);

/// Truth sample at (or just before) t.
const TruthSample& TruthAt(const std::vector<TruthSample>& truth, sim::TimeNs t_ns);

/// An analytic seabed: depth h(x, y) in W (NED, positive down).
struct Seabed {
  std::function<double(double, double)> depth;
  /// Ray intersection by marching + bisection; false if no hit within max_range_m.
  bool Intersect(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W, double max_range_m,
                 double* range_m) const;
};

Seabed FlatSeabed(double depth_m);
/// Rolling relief: sinusoids plus a few Gaussian bumps around depth_m (amplitude ~1–2 m, scale ~10 m).
Seabed RoughSeabed(double depth_m);

/// Multibeam spec: beams over [−half, +half] across track, noise figures, mount.
struct MbesSpec {
  sim::PoseVec X_BS = sim::PoseVec::Zero();   ///< the true mount (the beams go from it)
  std::optional<sim::PoseVec> X_BS_reported;  ///< the mount the pings say (processing's; default X_BS)
  int beams = 64;
  double half_aperture_rad = 1.0;
  double max_range_m = 80.0;
  double sigma_range_m = 0.0;  ///< noise drawn
  double sigma_angle_rad = 0.0;
  double reported_sigma_range_m = 0.02;  ///< what the ping says (P_δ)
  double reported_sigma_angle_rad = 0.002;
};

/// One ping over the seabed from the true vehicle pose; noise from Rng(seed, "mbes", ping_index).
sim::MbesPing SimulatePing(const Seabed& seabed, const sim::PoseVec& X_WB, const MbesSpec& spec, sim::TimeNs t_ns,
                           std::uint64_t ping_index, std::uint64_t seed);

/// Constant-twist body velocity profile.
TwistProfile ConstantTwist(const sim::Vector6d& nu);

/// A simulated survey: DR EKF over generated navigation, a multibeam over the seabed from the truth, and the
/// submap builder; the remaining data is flushed into a last submap.
struct Survey {
  std::vector<TruthSample> truth;
  std::vector<Submap> submaps;
  std::vector<PingDisplacement> dr;  ///< the filter's output at every ping
};
struct SurveySpec {
  NavSensorSpec nav;
  MbesSpec mbes;
  DrConfig dr;
  SubmapConfig submap;
  double ping_rate_hz = 2.0;
  std::uint64_t seed = 1;
  bool flush = true;
  DrState init_error = DrState::Zero();       ///< added to the true initial state given to the filter
  DrMatrix P0 = DrMatrix::Identity() * 1e-8;  ///< the filter's initial covariance
};
Survey RunSurvey(const std::vector<TruthSample>& truth, const Seabed& seabed, const SurveySpec& spec);

/// True pose of I in W for a submap (the truth vehicle pose at its central ping).
sim::PoseVec TrueSubmapPose(const Survey& s, const Submap& m);

/// χ² quantile (Wilson–Hilferty; accurate to < 0.5 % for k ≥ 10).
double ChiSquareQuantile(double p, double k);

/// NEES band for the mean of n runs of a k-dim statistic at 95 %: [lo, hi].
std::pair<double, double> NeesBand95(int runs, int dim);

}  // namespace seatwin::slam::test
