// The scenario key slam.backend (ekf | graph) and the pose-graph back end inside a run (issue 22).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scenarios/estimators.h"
#include "scenarios/scenario.h"
#include "sim/error.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

TEST(SlamBackend, KeyParsesAndReachesTheEstimator) {
  EXPECT_EQ(scenarios::EstimatorConfigFrom(scenarios::DefaultScenario().slam, false).backend,
            scenarios::SlamBackend::kEkf);
  const scenarios::Scenario s = scenarios::LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam: {backend: graph}\n", "s.yaml", ".");
  EXPECT_EQ(s.slam.backend, "graph");
  EXPECT_EQ(scenarios::EstimatorConfigFrom(s.slam, false).backend, scenarios::SlamBackend::kGraph);
  EXPECT_EQ(scenarios::LoadScenarioString(scenarios::SaveScenario(s), "r.yaml", "."), s);
  EXPECT_FALSE(scenarios::EstimatorConfigFrom(s.slam, false).estimate_roll_bias);
  const scenarios::Scenario b = scenarios::LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam: {backend: graph, estimate_roll_bias: true}\n", "s.yaml", ".");
  EXPECT_TRUE(scenarios::EstimatorConfigFrom(b.slam, false).estimate_roll_bias);
}

TEST(SlamBackend, RollBiasNeedsTheGraphBackend) {
  try {
    scenarios::LoadScenarioString("schema_version: 1\nrandom_seed: 1\nslam:\n  estimate_roll_bias: true\n", "s.yaml",
                                  ".");
    ADD_FAILURE() << "no error";
  } catch (const sim::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("s.yaml:4:23: key 'slam.estimate_roll_bias': expected false with slam.backend: ekf", 0), 0u)
        << what;
  }
}

// slam.roll_bias_rounds: the re-registrations of slam::SolveRollBiasAlternating (default 3; 0 = one solve)
TEST(SlamBackend, RollBiasRoundsKeyParsesAndReachesTheEstimator) {
  EXPECT_EQ(scenarios::EstimatorConfigFrom(scenarios::DefaultScenario().slam, false).roll_bias_rounds, 3);
  const scenarios::Scenario s = scenarios::LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam: {backend: graph, estimate_roll_bias: true, roll_bias_rounds: 0}\n",
      "s.yaml", ".");
  EXPECT_EQ(s.slam.roll_bias_rounds, 0);
  EXPECT_EQ(scenarios::EstimatorConfigFrom(s.slam, false).roll_bias_rounds, 0);
  EXPECT_EQ(scenarios::LoadScenarioString(scenarios::SaveScenario(s), "r.yaml", "."), s);
  try {
    scenarios::LoadScenarioString("schema_version: 1\nrandom_seed: 1\nslam:\n  roll_bias_rounds: -1\n", "s.yaml", ".");
    ADD_FAILURE() << "no error";
  } catch (const sim::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("s.yaml:4:21: key 'slam.roll_bias_rounds': expected a value in [0, 20]", 0), 0u) << what;
  }
}

// slam.blend_corrections (default true) and slam.picp.{robust_scale_m, estimate_rotation, residual_variance_factor}
// reach the estimator
TEST(SlamBackend, BlendAndPicpOptionKeysParseAndReachTheEstimator) {
  const scenarios::EstimatorConfig d = scenarios::EstimatorConfigFrom(scenarios::DefaultScenario().slam, false);
  EXPECT_TRUE(d.blend_corrections);
  EXPECT_EQ(d.slam.picp.robust_scale_m, 0.0);
  EXPECT_TRUE(d.slam.picp.estimate_rotation);
  EXPECT_TRUE(d.slam.picp.residual_variance_factor);  // on by default in the multibeam runs
  const scenarios::Scenario s = scenarios::LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam: {blend_corrections: false, picp: {robust_scale_m: 0.1, "
      "estimate_rotation: false, residual_variance_factor: false}}\n",
      "s.yaml", ".");
  const scenarios::EstimatorConfig c = scenarios::EstimatorConfigFrom(s.slam, false);
  EXPECT_FALSE(c.blend_corrections);
  EXPECT_EQ(c.slam.picp.robust_scale_m, 0.1);
  EXPECT_FALSE(c.slam.picp.estimate_rotation);
  EXPECT_FALSE(c.slam.picp.residual_variance_factor);
  EXPECT_EQ(scenarios::LoadScenarioString(scenarios::SaveScenario(s), "r.yaml", "."), s);
  try {
    scenarios::LoadScenarioString("schema_version: 1\nrandom_seed: 1\nslam:\n  picp: {robust_scale_m: -1}\n", "s.yaml",
                                  ".");
    ADD_FAILURE() << "no error";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("slam.picp.robust_scale_m"), std::string::npos) << e.what();
  }
}

TEST(SlamBackend, UnknownBackendIsALocatedInputErrorAndExitsTwo) {
  const std::string bad = "schema_version: 1\nrandom_seed: 1\nslam:\n  backend: gtsam\n";
  try {
    scenarios::LoadScenarioString(bad, "s.yaml", ".");
    ADD_FAILURE() << "no error";
  } catch (const sim::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("s.yaml:4:12: key 'slam.backend': expected one of", 0), 0u) << what;
    EXPECT_NE(what.find("gtsam"), std::string::npos) << what;
  }
  const fs::path dir = FreshTempDir("slam_backend_bad");
  std::ofstream(dir / "bad.yaml") << bad;
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + (dir / "bad.yaml").string(), &out), 2) << out;
  EXPECT_NE(out.find("bad.yaml:4:12: key 'slam.backend'"), std::string::npos) << out;
}

// the default scenario (a seabed survey with loop closures) run with each back end: the graph gives every
// estimate file, per-ping SLAM poses for the same pings, and poses of its own (not the EKF's, not DR's)
TEST(SlamBackend, GraphBackendRunsAndWritesTheEstimates) {
  const fs::path dir = FreshTempDir("slam_backend_run");
  // scenarios/default.yaml (it has no slam: section) cut to 600 s: 7 submaps, 6 registrations
  std::string base = Slurp(SourceDir() / "scenarios/default.yaml");
  const std::string duration = "duration_s: 1200.0";
  ASSERT_NE(base.find(duration), std::string::npos);
  base.replace(base.find(duration), duration.size(), "duration_s: 600.0");
  ASSERT_EQ(base.find("\nslam:"), std::string::npos);
  std::ofstream(dir / "graph.yaml") << base << "slam: {backend: graph}\n";
  std::ofstream(dir / "ekf.yaml") << base;
  std::string out;
  ASSERT_EQ(
      RunSeatwin("run " + (dir / "graph.yaml").string() + " --quiet --no-report --out " + (dir / "graph").string(),
                 &out),
      0)
      << out;
  ASSERT_EQ(
      RunSeatwin("run " + (dir / "ekf.yaml").string() + " --quiet --no-report --out " + (dir / "ekf").string(), &out),
      0)
      << out;
  const std::string graph = Slurp(dir / "graph/est/slam.tum"), ekf = Slurp(dir / "ekf/est/slam.tum");
  const std::string dr = Slurp(dir / "graph/est/dr.tum");
  ASSERT_GT(Lines(graph), 1000);
  EXPECT_EQ(Lines(graph), Lines(ekf));
  EXPECT_NE(graph, ekf);
  EXPECT_NE(graph, dr);
  EXPECT_EQ(dr, Slurp(dir / "ekf/est/dr.tum"));  // the back end changes nothing upstream
  for (const char* f : {"est/submaps.csv", "est/registrations.csv", "est/slam_map.ply", "metrics.json"})
    EXPECT_FALSE(Slurp(dir / "graph" / f).empty()) << f;
  EXPECT_EQ(Slurp(dir / "graph/est/registrations.csv"), Slurp(dir / "ekf/est/registrations.csv"));
  EXPECT_NE(Slurp(dir / "graph/metrics.json").find("\"slam.ate_rmse_m\""), std::string::npos);
  // the registrations' NEES with the noise the SLAM used (est/registrations.csv's R columns, eval/consistency.h)
  EXPECT_NE(Slurp(dir / "ekf/metrics.json").find("\"slam.registration_nees_mean\""), std::string::npos);
  // a dataset written before the R columns (21 of them, the last ones) is still scored, without that NEES
  fs::copy(dir / "ekf", dir / "old", fs::copy_options::recursive);
  std::istringstream rows(Slurp(dir / "ekf/est/registrations.csv"));
  std::ofstream old_csv(dir / "old/est/registrations.csv", std::ios::trunc);
  for (std::string row; std::getline(rows, row);) {
    std::size_t cut = row.size();
    for (int k = 0; k < 21; ++k) cut = row.rfind(',', cut - 1);
    old_csv << row.substr(0, cut) << '\n';
  }
  old_csv.close();
  fs::remove(dir / "old/metrics.json");  // (seatwin eval keeps the keys of an earlier metrics.json)
  ASSERT_EQ(RunSeatwin("eval " + (dir / "old").string(), &out), 0) << out;
  EXPECT_EQ(Slurp(dir / "old/metrics.json").find("slam.registration_nees"), std::string::npos);
  EXPECT_NE(Slurp(dir / "old/metrics.json").find("\"slam.picp_nees_mean\""), std::string::npos);
}

// the estimated roll bias in metrics.json: the default survey (opposite lines) cut to 600 s with the multibeam
// mount rolled 1° that calib/ does not know; one re-registration round (roll_bias_rounds: 1)
TEST(SlamBackend, RollBiasEstimateAndItsRoundsAreInTheMetrics) {
  const fs::path dir = FreshTempDir("slam_backend_roll_bias");
  std::string base = Slurp(SourceDir() / "scenarios/default.yaml");
  const std::string duration = "duration_s: 1200.0", mbes = "  mbes:\n    mode: physical";
  ASSERT_NE(base.find(duration), std::string::npos);
  ASSERT_NE(base.find(mbes), std::string::npos);
  base.replace(base.find(duration), duration.size(), "duration_s: 600.0");
  base.replace(base.find(mbes), mbes.size(), "  mbes:\n    X_BS_error: {rpy_deg: [1.0, 0.0, 0.0]}\n    mode: physical");
  std::ofstream(dir / "bias.yaml") << base << "slam: {backend: graph, estimate_roll_bias: true, roll_bias_rounds: 1}\n";
  std::string out;
  ASSERT_EQ(
      RunSeatwin("run " + (dir / "bias.yaml").string() + " --quiet --no-report --out " + (dir / "bias").string(), &out),
      0)
      << out;
  const std::string metrics = Slurp(dir / "bias/metrics.json");
  const auto value = [&](const std::string& key) {
    const std::size_t at = metrics.find("\"" + key + "\":");
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? std::nan("") : std::stod(metrics.substr(at + key.size() + 3));
  };
  EXPECT_NEAR(value("slam.roll_bias_deg"), 1.0, 0.2);
  EXPECT_GT(value("slam.roll_bias_sigma_deg"), 0.0);
  EXPECT_EQ(value("slam.roll_bias_rounds"), 1.0);
}

}  // namespace
}  // namespace seatwin::test
