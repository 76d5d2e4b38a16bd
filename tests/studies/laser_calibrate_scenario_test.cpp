// `seatwin laser-calibrate --scenario FILE` (studies/laser_calibrate.h ScenarioScanner, docs/laser.md §9.6): the
// scanner a scenario carries calibrated from its quick set; its estimate loads as that scenario's
// `sensors.laser_scanner.description` and is accepted as the belief (scenarios::LaserBelief), the default scanner's
// is refused, and the estimate lies within 3σ of the truth it was rendered by.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "scenarios/laser_records.h"
#include "scenarios/scenario.h"
#include "sim/error.h"
#include "studies/laser_calibrate.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Read(const fs::path& p) { return ReadFileBytes(p); }

// the scenario's text with `description: FILE` as the first key of its sensors.laser_scanner
scenarios::Scenario WithDescription(const fs::path& scenario_file, const fs::path& description) {
  std::string yaml = Read(scenario_file);
  const std::string key = "\n  laser_scanner:\n";
  const size_t at = yaml.find(key);
  EXPECT_NE(at, std::string::npos);
  yaml.insert(at + key.size(), "    description: " + description.string() + "\n");
  return scenarios::LoadScenarioString(yaml, scenario_file.string(), scenario_file.parent_path());
}

double Parameter(const json& report, const std::string& name, const char* field) {
  for (const json& p : report["parameters"])
    if (p["name"] == name) return p[field].get<double>();
  ADD_FAILURE() << name;
  return NAN;
}

TEST(LaserCalibrateScenario, TheEstimateOfAScenariosScannerIsAcceptedAsItsDescription) {
  const fs::path scenario_file = SourceDir() / "scenarios/reference/tank_pipe_laser_slam_short.yaml";
  const optics::LaserScannerConfig nominal = studies::ScenarioScanner(scenario_file);
  // the scenario's scanner, not the default one: the vehicle camera binned 4 × 4 and the file's scan
  EXPECT_EQ(nominal.camera.width_px, 480);
  EXPECT_EQ(nominal.camera.height_px, 300);
  EXPECT_EQ(nominal.scan.step_stride, 5);
  EXPECT_EQ(nominal.scan.camera_rate_hz, 50.0);
  const std::uint64_t seed = 2;
  const optics::LaserScannerConfig truth = studies::TruthScanner(nominal, seed);
  const fs::path dir = FreshTempDir("laser_calibrate_scenario");
  studies::RenderCalibrationSet(nominal, truth, studies::QuickCalibrationSet(), seed, dir / "images", 2);
  const studies::CalibrationFromImages r = studies::CalibrateFromImages(dir / "images", 2);
  std::ofstream(dir / "laser_scanner.json") << studies::DescriptionToJson(r.estimate);
  std::ofstream(dir / "default.json") << studies::DescriptionToJson(optics::LaserScannerConfig{});

  // the estimate as the scenario's description: loaded, accepted, and the belief is the estimate
  const scenarios::Scenario s = WithDescription(scenario_file, dir / "laser_scanner.json");
  ASSERT_TRUE(s.sensors.laser_scanner && s.sensors.laser_scanner->belief);
  EXPECT_EQ(studies::DescriptionToJson(scenarios::LaserBelief(*s.sensors.laser_scanner)),
            studies::DescriptionToJson(r.estimate));
  // the default scanner's description (laser-calibrate's nominal without --scenario) is refused
  const scenarios::Scenario d = WithDescription(scenario_file, dir / "default.json");
  EXPECT_THROW(scenarios::LaserBelief(*d.sensors.laser_scanner), sim::InputError);

  // the vehicle run of the calibrated scanner (OUT/truth/scenario_estimate.yaml): the truth drawn here forms the
  // images, the estimate is the belief, and the rest of the scenario is as it was
  const scenarios::Scenario v = scenarios::LoadScenarioString(
      studies::ScenarioWithScanner(scenario_file, truth, dir / "laser_scanner.json"), "scenario_estimate.yaml", dir);
  ASSERT_TRUE(v.sensors.laser_scanner);
  EXPECT_EQ(studies::DescriptionToJson(v.sensors.laser_scanner->model), studies::DescriptionToJson(truth));
  EXPECT_EQ(studies::DescriptionToJson(scenarios::LaserBelief(*v.sensors.laser_scanner)),
            studies::DescriptionToJson(r.estimate));
  scenarios::Scenario rest = v;
  *rest.sensors.laser_scanner = *s.sensors.laser_scanner;
  EXPECT_EQ(scenarios::SaveScenario(rest), scenarios::SaveScenario(s));
  EXPECT_NE(scenarios::SaveScenario(v), scenarios::SaveScenario(s));

  // the estimate against the truth: the main parameters within 3σ (measured: worst 1.88σ at seed 2), and the fit
  // moved most of the way from the nominal to the truth (the viewports 1–3° off, fx, fy 0.5 %): within a quarter of
  // the nominal's error (measured 0.4–9 %). Ω_L's tilt v, about the sheet direction, is weak at this set (σ 0.5°).
  const json report = studies::CompareWithTruth(r.report, nominal, truth);
  EXPECT_TRUE(report["main_within_3_sigma"].get<bool>()) << report["main_worst_abs_error_over_sigma"];
  const std::map<std::string, double> nominal_value{{"camera_port.tilt_u_rad", 0.0},
                                                    {"camera_port.tilt_v_rad", 0.0},
                                                    {"laser_port.tilt_u_rad", 0.0},
                                                    {"camera.fx_px", nominal.camera.fx_px},
                                                    {"camera.fy_px", nominal.camera.fy_px}};
  for (const auto& [name, nom] : nominal_value) {
    const double est = Parameter(report, name, "estimate"), tru = Parameter(report, name, "true");
    EXPECT_LT(std::abs(est - tru), 0.25 * std::abs(nom - tru)) << name << ": estimate " << est << " true " << tru;
  }
}

// a scenario without a laser scanner has none to calibrate: refused at the key, in that file
TEST(LaserCalibrateScenario, AScenarioWithoutAScannerIsRefusedAtItsKey) {
  const fs::path file = SourceDir() / "scenarios/default.yaml";
  try {
    studies::ScenarioScanner(file);
    ADD_FAILURE() << "no error";
  } catch (const sim::InputError& e) {
    EXPECT_EQ(e.key_path(), "sensors.laser_scanner");
    EXPECT_NE(std::string(e.what()).find("default.yaml"), std::string::npos) << e.what();
  }
}

// `--nominal FILE`: a description file read back as written; a missing one refused
TEST(LaserCalibrateScenario, ANominalDescriptionFileReadsBackAsWritten) {
  const fs::path dir = FreshTempDir("laser_calibrate_nominal");
  const optics::LaserScannerConfig scanner = studies::ScenarioScanner(
      SourceDir() / "scenarios/reference/tank_pipe_laser_slam_short.yaml");
  std::ofstream(dir / "nominal.json") << studies::DescriptionToJson(scanner);
  EXPECT_EQ(studies::DescriptionToJson(studies::DescriptionFromFile(dir / "nominal.json")),
            studies::DescriptionToJson(scanner));
  EXPECT_THROW(studies::DescriptionFromFile(dir / "absent.json"), sim::InputError);
}

}  // namespace
}  // namespace seatwin::test
