#include "scenarios/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scenarios/estimators.h"
#include "scenarios/sensing.h"
#include "sim/error.h"

namespace seatwin::scenarios {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadScenarioString(yaml, "s.yaml", ".");
  } catch (const sim::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, MandatoryKeys) {
  EXPECT_EQ(ErrorOf("random_seed: 1\n"),
            "s.yaml:1:1: key 'schema_version': expected the mandatory key 'schema_version', found nothing");
  EXPECT_EQ(ErrorOf("schema_version: 1\n"),
            "s.yaml:1:1: key 'random_seed': expected the mandatory key 'random_seed', found nothing");
  EXPECT_EQ(ErrorOf("schema_version: 2\nrandom_seed: 1\n"),
            "s.yaml:1:17: key 'schema_version': expected a value in [1, 1], found '2'");
  EXPECT_EQ(ErrorOf("- a\n- b\n"),
            "s.yaml:1:1: expected a mapping with schema_version and random_seed, found a list of 2 items");
}

TEST(Scenario, DefaultLoadsAndRoundTrips) {
  const Scenario s = DefaultScenario();
  EXPECT_EQ(s.schema_version, kSchemaVersion);
  EXPECT_EQ(s.random_seed, 42u);
  const Scenario back = LoadScenarioString(SaveScenario(s), "resolved.yaml", ".");
  EXPECT_EQ(back, s);
  EXPECT_EQ(SaveScenario(back), SaveScenario(s));
}

TEST(Scenario, ExpectationsRoundTrip) {
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 3\nexpect:\n  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, "
      "ratio: 0.6}\n  - {metric: slam.cells, below: 1000}\n",
      "s.yaml", ".");
  ASSERT_EQ(s.expect.size(), 2u);
  EXPECT_EQ(s.expect[0].ratio, 0.6);
  EXPECT_EQ(*s.expect[1].below, 1000.0);
  EXPECT_EQ(LoadScenarioString(SaveScenario(s), "r.yaml", "."), s);
}

TEST(Scenario, MissingFileIsAnInputError) {
  try {
    LoadScenarioFile("/nonexistent/seatwin.yaml");
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/seatwin.yaml: cannot open file for reading");
  }
}

}  // namespace
}  // namespace seatwin::scenarios

namespace seatwin::scenarios {
namespace {

TEST(Scenario, CrossFieldErrorsAreLocatedAtTheirKey) {
  const std::string err = ErrorOf("schema_version: 1\nrandom_seed: 1\nmission:\n  type: waypoints\n");
  // the validator names the mission; the loader adds where the mission section is
  EXPECT_EQ(err.rfind("s.yaml:4:3: key 'mission", 0), 0u) << err;
}

TEST(Scenario, MissingGltfIsLocated) {
  const std::string err = ErrorOf(
      "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - {name: wreck, gltf: nowhere/wreck.glb}\n");
  EXPECT_EQ(err.rfind("s.yaml:5:27: key 'world.objects[0].gltf': expected an existing .gltf/.glb file, found "
                      "'nowhere/wreck.glb'",
                      0),
            0u)
      << err;
}

TEST(Scenario, UnknownNestedKeyNamesItsFullPath) {
  const std::string err = ErrorOf("schema_version: 1\nrandom_seed: 1\nvehicle:\n  mass_kgs: 3\n");
  EXPECT_EQ(err.rfind("s.yaml:4:3: key 'vehicle.mass_kgs': expected one of the known keys (", 0), 0u) << err;
}

// sensors.laser_scanner.description: FILE (a description as `seatwin laser-calibrate` writes it: JSON, which is
// YAML) is the scanner's belief; the truth (`model`) stays the scenario's keys; a bad file is located in it
TEST(Scenario, LaserScannerDescriptionIsTheBelief) {
  const auto dir = std::filesystem::temp_directory_path() / "seatwin_laser_description";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "good.json") << "{\n  \"camera\": {\"fx_px\": 1234.5, \"fy_px\": 1233.5},\n"
                                      "  \"laser_port\": {\"inner_offset_m\": 0.0123}\n}\n";
  std::ofstream(dir / "syntax.json") << "{\n  \"camera\": {\"fx_px\": 1234.5,, }\n";
  std::ofstream(dir / "key.json") << "{\n  \"camera\": {\"fxx_px\": 1234.5}\n}\n";
  const auto load = [&](const std::string& file) {
    return LoadScenarioString(
        "schema_version: 1\nrandom_seed: 1\nsensors:\n  laser_scanner:\n    description: " + file + "\n", "s.yaml",
        dir);
  };
  const Scenario s = load("good.json");
  ASSERT_TRUE(s.sensors.laser_scanner && s.sensors.laser_scanner->belief);
  const auto& l = *s.sensors.laser_scanner;
  EXPECT_EQ(l.belief->camera.fx_px, 1234.5);
  EXPECT_EQ(l.belief->camera.fy_px, 1233.5);
  EXPECT_EQ(l.belief->laser_port.inner_offset_m, 0.0123);
  EXPECT_NE(l.model.camera.fx_px, 1234.5);  // the truth is not the belief
  EXPECT_EQ(*l.description, (dir / "good.json").string());
  EXPECT_EQ(LoadScenarioString(SaveScenario(s), "r.yaml", "."), s);
  const auto error = [&](const std::string& file) {
    try {
      load(file);
    } catch (const sim::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string syntax = error("syntax.json"), key = error("key.json"), missing = error("none.json");
  EXPECT_EQ(syntax.rfind((dir / "syntax.json").string() + ":3:1: syntax error", 0), 0u) << syntax;
  EXPECT_EQ(key.rfind((dir / "key.json").string() + ":2:14: key 'camera.fxx_px'", 0), 0u) << key;
  EXPECT_EQ(missing.rfind("s.yaml:5:18: key 'sensors.laser_scanner.description': expected an existing file", 0), 0u)
      << missing;
}

TEST(Scenario, GpsAndLaserScannerKeysLoadValidateAndRoundTrip) {
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  gps: {rate_hz: 2.0}\n  laser_scanner:\n"
      "    X_BS: {translation_m: [0.4, 0.0, 0.3], rpy_deg: [0.0, 0.0, 90.0]}\n    scan: {step_stride: 50}\n",
      "s.yaml", ".");
  ASSERT_TRUE(s.sensors.gps && s.sensors.laser_scanner);
  EXPECT_EQ(s.sensors.gps->rate_hz, 2.0);
  // unset scanner keys keep the vehicle scanner's (binned, cheap) defaults
  EXPECT_EQ(s.sensors.laser_scanner->model.camera.width_px, 480);
  EXPECT_EQ(s.sensors.laser_scanner->model.scan.step_stride, 50);
  EXPECT_EQ(LoadScenarioString(SaveScenario(s), "r.yaml", "."), s);
  // the config → model factory makes one model per key, in key order, named after it
  const auto models = MakeSensorModels(s.sensors);
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(sensors::NameOf(*models[0]), "gps");
  EXPECT_EQ(sensors::KindOf(*models[1]), sim::RecordKind::kLaserStripes);
  // a scanner's cross-field error and an unknown key name their full path
  const std::string bad = ErrorOf(
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  laser_scanner:\n    scan: {step_begin: 10, step_end: 0}\n");
  EXPECT_NE(bad.find("key 'sensors.laser_scanner.scan.step_end'"), std::string::npos) << bad;
  const std::string typo = ErrorOf("schema_version: 1\nrandom_seed: 1\nsensors:\n  gps: {rate: 2}\n");
  EXPECT_EQ(typo.rfind("s.yaml:4:9: key 'sensors.gps.rate': expected one of the known keys (", 0), 0u) << typo;
  // one image per dynamics step at most (the thesis's 250 Hz camera needs vehicle.rate_hz ≥ 250)
  const std::string fast = ErrorOf(
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  laser_scanner:\n    scan: {camera_rate_hz: 250.0}\n");
  EXPECT_NE(fast.find("key 'sensors.laser_scanner.scan.camera_rate_hz': expected at most vehicle.rate_hz"),
            std::string::npos)
      << fast;
}

TEST(Scenario, SlamConsistencyOptionsReachTheEstimator) {
  // slam/pose_slam.h's frame anchor and direction gate (docs/slam.md "Diagnosis"): off unless set
  const EstimatorConfig off = EstimatorConfigFrom(DefaultScenario().slam, false);
  EXPECT_FALSE(off.slam.frame_anchor);
  EXPECT_FALSE(off.slam.direction_gate);
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam: {navigation_floor: true, frame_anchor: true, direction_gate: true}\n",
      "s.yaml", ".");
  const EstimatorConfig on = EstimatorConfigFrom(s.slam, false);
  EXPECT_TRUE(on.slam.frame_anchor);
  EXPECT_TRUE(on.slam.direction_gate);
  EXPECT_TRUE(on.slam.navigation_floor);
  EXPECT_EQ(LoadScenarioString(SaveScenario(s), "r.yaml", "."), s);
}

TEST(Scenario, PicpOverridesReachTheEstimator) {
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nslam:\n  picp: {degeneracy_ratio: 1.0e-5, max_iterations: 90}\n", "s.yaml",
      ".");
  const EstimatorConfig c = EstimatorConfigFrom(s.slam, false);
  EXPECT_EQ(c.slam.picp.degeneracy_ratio, 1e-5);
  EXPECT_EQ(c.slam.picp.max_iterations, 90);
  // unset keys keep slam::PicpConfig's defaults
  EXPECT_EQ(c.slam.picp.point_to_point_min_sigma_m, slam::PicpConfig{}.point_to_point_min_sigma_m);
  EXPECT_EQ(EstimatorConfigFrom(DefaultScenario().slam, false).slam.picp.degeneracy_ratio,
            slam::PicpConfig{}.degeneracy_ratio);
  EXPECT_EQ(LoadScenarioString(SaveScenario(s), "r.yaml", "."), s);
  const std::string err = ErrorOf("schema_version: 1\nrandom_seed: 1\nslam:\n  picp:\n    chi2: 3\n");
  EXPECT_EQ(err.rfind("s.yaml:5:5: key 'slam.picp.chi2': expected one of the known keys (", 0), 0u) << err;
  EXPECT_NE(ErrorOf("schema_version: 1\nrandom_seed: 1\nslam: {picp: {max_iterations: 0}}\n")
                .find("slam.picp.max_iterations"),
            std::string::npos);
}

}  // namespace
}  // namespace seatwin::scenarios
