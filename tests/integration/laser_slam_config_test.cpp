// The laser SLAM's settings reach the estimator (scenarios/laser_dead_reckoning.h, `LaserSlamConfigOfRun`): the
// run's `slam:` section, read back from its scenario.resolved.yaml, is the configuration slam::LaserSlam runs with,
// and a setting changes what the registrations do. Before this test the laser SLAM ran with a fixed configuration,
// whatever the scenario said (two runs with different `slam:` values gave the same numbers).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scenarios/laser_dead_reckoning.h"
#include "scenarios/scenario.h"
#include "sensors/sensor_io.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "test_utils/cli.h"
#include "test_utils/laser_hold_scenario.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

// the vehicle holds station 2.5 m over the default tank's floor objects, the scanner looking down: scans of 56 steps
// at 25 Hz (as tests/integration/laser_records_test.cpp), long enough for a few submaps
const std::string kScenario = test::LaserHoldScenario("laser_slam_config", "12.0");  // test_utils/laser_hold_scenario.h

// the run's scenario.resolved.yaml with its `slam:` section replaced by `slam` (a YAML mapping)
void WithSlamSection(const fs::path& run, const std::string& slam) {
  scenarios::Scenario s = scenarios::LoadScenarioFile(run / "scenario.resolved.yaml");
  s.slam = scenarios::LoadScenarioString(std::string(kScenario) + "slam: " + slam, "slam.yaml", run).slam;
  std::ofstream(run / "scenario.resolved.yaml") << scenarios::SaveScenario(s);
}

TEST(LaserSlamConfig, TheRunsSlamSectionIsTheConfigurationTheLaserSlamRunsWith) {
  const fs::path dir = FreshTempDir("laser_slam_config"), run = dir / "run";
  std::string out;
  ASSERT_EQ(RunScenarioText(dir, kScenario, run, &out), 0) << out;
  const scenarios::LaserDeadReckoning defaults = scenarios::RunLaserDeadReckoning(run);
  ASSERT_TRUE(defaults.slam_config.has_value());
  ASSERT_GE(defaults.registrations.size(), 1u) << "the fixture must register at least one pair";
  const slam::LaserSlamConfig d = *defaults.slam_config;

  WithSlamSection(run,
                  "{overlap_fraction: 0.2, gate_probability: 0.9, registration_covariance_scale: 7.0,\n"
                  "       augmentation_noise_scale: 3.0, update_roll_pitch: false, degenerate_policy: skip,\n"
                  "       picp: {max_iterations: 2, degeneracy_ratio: 0.02, point_to_point_min_sigma_m: 0.5,\n"
                  "              robust_scale_m: 0.05, estimate_rotation: true}}\n");
  const scenarios::LaserDeadReckoning set = scenarios::RunLaserDeadReckoning(run);
  ASSERT_TRUE(set.slam_config.has_value());
  const slam::LaserSlamConfig& c = *set.slam_config;
  // every value the section sets, where the estimator reads it (and each differs from the default run's)
  EXPECT_EQ(c.slam.overlap_fraction, 0.2);
  EXPECT_EQ(c.slam.gate_probability, 0.9);
  EXPECT_EQ(c.slam.registration_covariance_scale, 7.0);
  EXPECT_EQ(c.slam.augmentation_noise_scale, 3.0);
  EXPECT_FALSE(c.slam.update_roll_pitch);
  EXPECT_EQ(c.slam.degenerate_policy, slam::DegeneratePolicy::kSkip);
  EXPECT_EQ(c.slam.picp.max_iterations, 2);
  EXPECT_EQ(c.slam.picp.degeneracy_ratio, 0.02);
  EXPECT_EQ(c.slam.picp.point_to_point_min_sigma_m, 0.5);
  EXPECT_EQ(c.slam.picp.robust_scale_m, 0.05);
  EXPECT_TRUE(c.slam.picp.estimate_rotation);
  EXPECT_TRUE(c.use_coarse) << "with the rotation estimated, the coarse stage runs again";
  // the tank wiring's defaults: 3 cm means, translation only without the coarse stage, Geman-McClure 1 cm
  EXPECT_EQ(d.voxel_m, 0.03);
  EXPECT_FALSE(d.slam.picp.estimate_rotation);
  EXPECT_FALSE(d.use_coarse);
  EXPECT_EQ(d.slam.picp.robust_scale_m, 0.01);
  EXPECT_NE(d.slam.gate_probability, 0.9);
  EXPECT_NE(d.slam.registration_covariance_scale, 7.0);
  EXPECT_NE(d.slam.picp.max_iterations, 2);
  // and they act: no pICP runs past 2 iterations (the default run's did, or converged in more)
  ASSERT_GE(set.registrations.size(), 1u);
  for (const auto& r : set.registrations) EXPECT_LE(r.result.iterations, 2);
  bool longer = false;
  for (const auto& r : defaults.registrations) longer |= r.result.iterations > 2;
  EXPECT_TRUE(longer) << "the default run's registrations all ended within 2 iterations: the check cannot fail";
}

TEST(LaserSlamConfig, SlamDisabledRunsNoLaserSlamAndABadSectionIsALocatedRefusal) {
  const fs::path dir = FreshTempDir("laser_slam_config_off");
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.resolved.yaml") << kScenario << "slam: {enabled: false}\n";
  EXPECT_FALSE(scenarios::LaserSlamConfigOfRun(dir).has_value());
  std::ofstream(dir / "scenario.resolved.yaml") << kScenario << "slam: {picp: {max_iterations: 0}}\n";
  EXPECT_THROW(scenarios::LaserSlamConfigOfRun(dir), sim::InputError);
  fs::remove(dir / "scenario.resolved.yaml");  // no resolved scenario: the defaults
  ASSERT_TRUE(scenarios::LaserSlamConfigOfRun(dir).has_value());
  EXPECT_EQ(scenarios::LaserSlamConfigOfRun(dir)->slam.gate_probability, scenarios::SlamSection{}.gate_probability);
}

TEST(LaserSlamConfig, TheDvlBiasIsTheJanusVelocityOfTheBeamBiasesMonteCarlo) {
  // Monte Carlo of the generating process: four beams at α from vertical, azimuths 45° + 90° i, each with a constant
  // bias b_i ~ N(0, σ²); the body velocity is the least-squares solution of d_iᵀ v = b_i; its x and y spread is
  // DvlHorizontalBiasSigma
  sensors::nav::DvlConfig dvl;
  dvl.beam_bias_sigma_mps = 0.0014;
  dvl.beam_angle_deg = 30.0;
  const double a = dvl.beam_angle_deg * M_PI / 180.0;
  Eigen::Matrix<double, 4, 3> D;
  for (int i = 0; i < 4; ++i) {
    const double psi = (45.0 + 90.0 * i) * M_PI / 180.0;
    D.row(i) << std::sin(a) * std::cos(psi), std::sin(a) * std::sin(psi), std::cos(a);
  }
  const Eigen::Matrix<double, 3, 4> pinv = (D.transpose() * D).inverse() * D.transpose();
  sim::Rng rng(7, sim::StreamId("dvl_bias_mc"), 0);
  const int n = 40000;
  double sxx = 0.0, syy = 0.0;
  for (int k = 0; k < n; ++k) {
    Eigen::Vector4d b;
    for (int i = 0; i < 4; ++i) b(i) = dvl.beam_bias_sigma_mps * rng.Normal();
    const Eigen::Vector3d v = pinv * b;
    sxx += v.x() * v.x();
    syy += v.y() * v.y();
  }
  const double sigma = scenarios::DvlHorizontalBiasSigma(dvl);
  EXPECT_NEAR(sigma, 0.00198, 1e-5);  // the tank's figure (scenarios/reference/tank_pipe_laser_slam*.yaml)
  EXPECT_NEAR(std::sqrt(sxx / n) / sigma, 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(syy / n) / sigma, 1.0, 0.02);
}

// The bias the laser SLAM models is the vehicle's belief (calib/nominal.json, noise.dvl.velocity_bias_mps), not the
// scenario's truth DVL: a run whose belief differs from its truth runs with the belief (before: the truth's
// DvlHorizontalBiasSigma, 4.24 mm/s here, whatever the belief said).
TEST(LaserSlamConfig, TheVelocityBiasIsTheVehiclesBeliefInNominalJson) {
  const fs::path dir = FreshTempDir("laser_slam_config_dvl");
  fs::create_directories(dir / "calib");
  scenarios::Scenario s = scenarios::LoadScenarioString(kScenario, "laser.yaml", dir);
  ASSERT_TRUE(s.sensors.dvl.has_value());
  s.sensors.dvl->beam_bias_sigma_mps = 0.003;  // the truth: σ_b = 4.24 mm/s
  std::ofstream(dir / "scenario.resolved.yaml") << scenarios::SaveScenario(s);
  sim::NominalCalibration belief;
  belief.noise["dvl"]["velocity_mps"] = 0.004;
  belief.noise["dvl"]["velocity_bias_mps"] = 0.0011;
  std::ofstream(dir / "calib/nominal.json") << sim::NominalCalibrationToJson(belief);
  ASSERT_TRUE(scenarios::LaserSlamConfigOfRun(dir).has_value());
  EXPECT_EQ(scenarios::LaserSlamConfigOfRun(dir)->velocity_bias_sigma_mps, 0.0011);
  belief.noise["dvl"].erase("velocity_bias_mps");  // no bias believed: none modelled
  std::ofstream(dir / "calib/nominal.json") << sim::NominalCalibrationToJson(belief);
  EXPECT_EQ(scenarios::LaserSlamConfigOfRun(dir)->velocity_bias_sigma_mps, 0.0);
  fs::remove(dir / "calib/nominal.json");
  EXPECT_EQ(scenarios::LaserSlamConfigOfRun(dir)->velocity_bias_sigma_mps, 0.0);
  belief.noise["dvl"]["velocity_bias_mps"] = -0.001;  // a refusal located at the file and key
  std::ofstream(dir / "calib/nominal.json") << sim::NominalCalibrationToJson(belief);
  try {
    (void)scenarios::LaserSlamConfigOfRun(dir);
    ADD_FAILURE() << "a negative bias was accepted";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise.dvl.velocity_bias_mps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nominal.json"), std::string::npos) << e.what();
  }
}

// The AHRS beliefs reach the laser SLAM as they reach the multibeam's (scenarios::ApplyNavigationBelief): the heading
// random walk chains the submaps' headings (with slam.chain_heading, the default) and the roll/pitch bias is the
// considered parameter of the reported covariance. Before, the laser SLAM held every submap's heading absolute with the
// AHRS's averaged white noise and its NEES was ≈ 750 at the tank run's seed 1 (tests/slam/common_heading_test.cpp has
// the Monte Carlo).
TEST(LaserSlamConfig, TheAhrsBeliefsChainTheHeadingAndAreConsidered) {
  const fs::path dir = FreshTempDir("laser_slam_config_ahrs");
  fs::create_directories(dir / "calib");
  std::ofstream(dir / "scenario.resolved.yaml")
      << scenarios::SaveScenario(scenarios::LoadScenarioString(kScenario, "laser.yaml", dir));
  sim::NominalCalibration belief;
  belief.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = 1.7e-4;
  belief.noise["ahrs"]["roll_pitch_bias_rad"] = 8.7e-4;
  std::ofstream(dir / "calib/nominal.json") << sim::NominalCalibrationToJson(belief);
  const auto c = scenarios::LaserSlamConfigOfRun(dir);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->slam.heading_random_walk_rad_per_sqrt_s, 1.7e-4);
  EXPECT_EQ(c->slam.attitude_bias_sigma_rad, Eigen::Vector2d(8.7e-4, 8.7e-4));
  EXPECT_TRUE(c->blend_corrections);
  WithSlamSection(dir, "{chain_heading: false, blend_corrections: false}");
  const auto off = scenarios::LaserSlamConfigOfRun(dir);
  EXPECT_EQ(off->slam.heading_random_walk_rad_per_sqrt_s, 0.0);
  EXPECT_EQ(off->slam.attitude_bias_sigma_rad, Eigen::Vector2d(8.7e-4, 8.7e-4));
  EXPECT_FALSE(off->blend_corrections);
  belief.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = -1.0;  // a refusal located at the file and key
  std::ofstream(dir / "calib/nominal.json") << sim::NominalCalibrationToJson(belief);
  WithSlamSection(dir, "{chain_heading: true}");
  try {
    (void)scenarios::LaserSlamConfigOfRun(dir);
    ADD_FAILURE() << "a negative random walk was accepted";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise.ahrs.heading_random_walk_rad_per_sqrt_s"), std::string::npos)
        << e.what();
  }
}

// The DVL's belief written into calib/nominal.json carries that bias: the Janus velocity of the datasheet's beam bias
// (DvlHorizontalBiasSigma, Monte Carlo above), so the tank runs model the 1.98 mm/s they modelled before.
TEST(LaserSlamConfig, TheDvlBeliefCarriesTheJanusVelocityBias) {
  sensors::nav::DvlConfig dvl;
  dvl.beam_bias_sigma_mps = 0.0014;
  dvl.beam_angle_deg = 30.0;
  sim::NominalCalibration calib;
  sensors::AddBelief(sensors::SensorModel(sensors::nav::DvlModel(dvl, "dvl")), &calib);
  EXPECT_DOUBLE_EQ(calib.noise["dvl"]["velocity_bias_mps"], scenarios::DvlHorizontalBiasSigma(dvl));
  EXPECT_NEAR(calib.noise["dvl"]["velocity_bias_mps"], 0.00198, 1e-5);
}

}  // namespace
}  // namespace seatwin::test
