#pragma once
/// @file
/// Fixtures of the pose-based SLAM tests: a lawnmower truth with overlapping legs, a survey runner that can
/// bias the DVL (an error the DR filter does not know about) and simulate USBL fixes, and scoring helpers.
/// Built on tests/slam/slam_fixtures.h; the SLAM code under test only sees the records.

#include <functional>
#include <vector>

#include "sim/records.h"
#include "slam/pose_slam.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam::test {

/// Lawnmower at constant depth: `legs` straight legs of `leg_length_m` along heading0, joined by U-turns
/// of diameter `spacing_m` (alternating sides), at `speed_mps`.
struct LawnmowerSpec {
  int legs = 4;
  double leg_length_m = 60.0;
  double spacing_m = 12.0;
  double speed_mps = 1.0;
  sim::PoseVec X_WB0 = sim::MakePose(-30.0, -20.0, 20.0, 0.0, 0.0, 0.0);
  double dt_s = 0.01;
};
std::vector<TruthSample> LawnmowerTruth(const LawnmowerSpec& spec);

/// USBL fix simulation (same geometry and stamping as sensors/nav/usbl.h: the record time is the
/// interrogation time + 2ρ/c + latency): Gaussian polar noise, every `outlier_every`-th fix (0: none)
/// offset by `outlier_offset_W_m`.
struct UsblSimSpec {
  double rate_hz = 0.5;
  Eigen::Vector3d r_BT_B_m{0.0, 0.0, -0.5};
  Eigen::Vector3d p_WU_W_m{0.0, 0.0, 1.0};
  double range_sigma_m = 0.05, range_sigma_fraction = 0.001;
  double bearing_sigma_rad = 0.3 * M_PI / 180.0, elevation_sigma_rad = 0.3 * M_PI / 180.0;
  double latency_s = 0.0;
  double sound_speed_mps = 1500.0;
  int outlier_every = 0;
  Eigen::Vector3d outlier_offset_W_m{20.0, -15.0, 0.0};
};
std::vector<sim::UsblFix> SimulateUsbl(const std::vector<TruthSample>& truth, const UsblSimSpec& spec,
                                       std::uint64_t seed);

/// RunSurvey of slam_fixtures.h with a constant bias added to every DVL velocity (in S).
Survey RunBiasedSurvey(const std::vector<TruthSample>& truth, const Seabed& seabed, const SurveySpec& spec,
                       const Eigen::Vector3d& dvl_bias_S_mps);

/// Navigation spec and matching DR config with white noise of the given figures.
SurveySpec NoisySurveySpec(double sigma_dvl_mps, double sigma_yaw_rad, std::uint64_t seed);

/// A seabed with relief at 4–12 m scales everywhere (amplitude ~1.5 m) around depth_m: registrable in
/// all six directions.
Seabed RockySeabed(double depth_m);

/// Runs PoseSlam over a survey's submaps.
PoseSlam RunSlam(const Survey& s, const PoseSlamConfig& config);

/// RMS horizontal+vertical position error of poses against the true submap poses.
double PositionRmse(const Survey& s, const std::vector<sim::PoseVec>& poses);

}  // namespace seatwin::slam::test
