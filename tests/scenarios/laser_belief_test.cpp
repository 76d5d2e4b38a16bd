// The laser scanner's belief feeds the twin (issue 20, scenarios/laser_records.h): the true scanner (the
// scenario's `sensors.laser_scanner` keys) forms the images and their pixels; the belief (`description: FILE`,
// e.g. what `seatwin laser-calibrate` writes) is calib/laser_scanner.yaml and triangulates the clouds, in
// `seatwin run` and again in `seatwin slam`. A wrong belief puts the clouds off their truth by the
// triangulation's error for that miscalibration; the true one puts them back on the noise floor.
//
// Cost: four runs of a 2.3 s hold (one full scan of 56 steps and the start of the next), one `seatwin slam`,
// and `seatwin validate` five times.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <tuple>

#include "optics/stripe_cloud.h"
#include "scenarios/laser_offline.h"
#include "scenarios/scenario.h"
#include "sim/dataset.h"
#include "sim/ply.h"
#include "sim/sensor_streams.h"
#include "studies/laser_calibrate.h"
#include "test_utils/cli.h"
#include "test_utils/laser_hold_scenario.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScans = "sensors/laser_scanner/scans";
constexpr const char* kScansTruth = "truth/laser_scanner_scans";
constexpr double kColumnSigmaPx = 0.3;  // the hold scenario's column_sigma_px (the default); row_sigma_px 0

// the hold scenario (test_utils/laser_hold_scenario.h), 2.3 s: one full scan and the start of the next
std::string HoldScenario() { return LaserHoldScenario("laser_belief", "2.3"); }

// the true scanner of the miscalibration runs: the laser viewport tilted 2° further towards the camera than the
// nominal 15° (about y_C, in the triangulation plane) and the camera viewport 5 mm farther (inner_offset 15 mm)
std::string TruthKeys() {
  const double a = 17.0 * std::numbers::pi / 180.0;
  return "    laser_port: {normal: [" + sim::FormatDouble(-std::sin(a)) + ", 0.0, " + sim::FormatDouble(std::cos(a)) +
         "]}\n    camera_port: {inner_offset_m: 0.015}\n";
}

// the scanner a scenario text describes (its truth, `model`)
optics::LaserScannerConfig ScannerOf(const std::string& yaml) {
  return scenarios::LoadScenarioString(yaml, "s.yaml", ".").sensors.laser_scanner->model;
}

std::vector<std::string> ScanFiles(const fs::path& run) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(run / kScans)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

sim::PlyTable ReadPly(const fs::path& p) { return sim::PlyFromBinary(sim::ReadFile(p), p.string()); }

// the mean distance (mm) of the cloud's points to their true ones, over the points with a true stripe
double MeanErrorMm(const fs::path& run) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const std::string& f : ScanFiles(run)) {
    const sim::PlyTable t = ReadPly(run / kScansTruth / f);
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if ((*t.Int("object_id"))[i] < 0) continue;
      const auto at = [&](const char* c) { return static_cast<double>((*t.Float(c))[i]); };
      sum += std::hypot(at("x") - at("true_x"), at("y") - at("true_y"), at("z") - at("true_z"));
      ++n;
    }
  }
  EXPECT_GT(n, 5000u) << run;
  return 1e3 * sum / static_cast<double>(std::max<std::size_t>(n, 1));
}

// `seatwin run` of `yaml` (written to dir/name.yaml) into dir/name; asserts success
fs::path RunScenario(const fs::path& dir, const std::string& name, const std::string& yaml) {
  std::ofstream(dir / (name + ".yaml")) << yaml;
  std::string out;
  const fs::path run = dir / name;
  EXPECT_EQ(
      RunSeatwin("run " + (dir / (name + ".yaml")).string() + " --quiet --no-report --threads 2 --out " + run.string(),
                 &out),
      0)
      << out;
  return run;
}

class LaserBelief : public ::testing::Test {
 protected:
  // the true scanner's run without a description: its belief is its truth (the noise floor)
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshTempDir("laser_belief"));
    truth_yaml_ = new std::string(HoldScenario() + TruthKeys());
    truth_run_ = new fs::path(RunScenario(*dir_, "truth", *truth_yaml_));
  }
  static void TearDownTestSuite() { delete dir_, delete truth_yaml_, delete truth_run_; }
  // the true scanner's run with `description` (written to dir/file) as its belief
  static fs::path RunWithBelief(const std::string& name, const std::string& file, const std::string& description) {
    std::ofstream(*dir_ / file) << description;
    // (absolute: the run's scenario.resolved.yaml keeps the path, and is read again from the run's folder)
    return RunScenario(*dir_, name, *truth_yaml_ + "    description: " + (*dir_ / file).string() + "\n");
  }
  // the checks below, on the one run of the true scanner (one test: CTest runs each test in its own process)
  static void NominalBeliefOnAMiscalibratedTruthTriangulatesItsPixelsOffTheirTruth();
  static void TrueDescriptionInLaserCalibratesFormatIsBackOnTheNoiseFloor();
  static void ColumnCentreErrorMovesEveryPointByItsFirstOrderJacobian();
  static fs::path* dir_;
  static std::string* truth_yaml_;
  static fs::path* truth_run_;
};
fs::path* LaserBelief::dir_ = nullptr;
std::string* LaserBelief::truth_yaml_ = nullptr;
fs::path* LaserBelief::truth_run_ = nullptr;

// the nominal belief (viewports at their nominal 15° and 10 mm) on the miscalibrated truth: calib/ holds the
// belief as given, the pixels are the truth's, the clouds are the belief's triangulation of them and lie far
// off their truth (measured 255 mm mean against a 5.6 mm floor: 46×; the 2° tilt turns the refracted sheet by
// ≈ 0.5° (1 − cos θ_a /(n_w cos θ_w) of the tilt), ≈ 22 mm across it at 2.5 m, and the triangulation at
// the camera-sheet angle γ ≈ b/r ≈ 5° stretches that ×1/sin γ along the camera ray); `seatwin slam` makes the
// same clouds from the files alone
void LaserBelief::NominalBeliefOnAMiscalibratedTruthTriangulatesItsPixelsOffTheirTruth() {
  const std::string nominal = scenarios::LaserDescriptionToYaml(ScannerOf(HoldScenario()));
  const fs::path run = RunWithBelief("nominal_belief", "nominal.yaml", nominal);
  EXPECT_EQ(sim::ReadFile(run / "calib/laser_scanner.yaml"), nominal) << "the belief, as given";
  EXPECT_NE(sim::ReadFile(*truth_run_ / "calib/laser_scanner.yaml"), nominal);
  EXPECT_TRUE(sim::ReadFile(run / "sensors/laser_scanner/stripes.bin") ==
              sim::ReadFile(*truth_run_ / "sensors/laser_scanner/stripes.bin"))
      << "the pixels are the true scanner's: the belief does not form them";
  // the clouds: the belief's triangulation of the recorded pixels (not the truth's)
  const auto stripes = sim::LaserStripesFromBinary(sim::ReadFile(run / "sensors/laser_scanner/stripes.bin"), "s");
  const Eigen::Vector2d sigma(kColumnSigmaPx, 0.0);
  const auto with_belief = optics::TriangulateScans(
      optics::StripeTriangulator(scenarios::LaserDescriptionFromYaml(nominal, "n"), sigma), stripes);
  const auto with_truth = optics::TriangulateScans(optics::StripeTriangulator(ScannerOf(*truth_yaml_), sigma), stripes);
  ASSERT_EQ(ScanFiles(run).size(), with_belief.size());
  for (std::size_t k = 0; k < with_belief.size(); ++k) {
    const std::string f = optics::ScanCloudFileName(with_belief[k].scan_index), bytes = sim::ReadFile(run / kScans / f);
    EXPECT_TRUE(bytes == optics::ScanCloudPly(with_belief[k])) << f << ": not the belief's triangulation";
    EXPECT_FALSE(bytes == optics::ScanCloudPly(with_truth[k])) << f << ": the truth's triangulation";
  }
  const double floor_mm = MeanErrorMm(*truth_run_), wrong_mm = MeanErrorMm(run);
  EXPECT_LT(floor_mm, 10.0);
  EXPECT_GT(wrong_mm, 20.0 * floor_mm) << "floor " << floor_mm << " mm";
  EXPECT_GT(wrong_mm, 150.0);
  EXPECT_LT(wrong_mm, 400.0);
  // seatwin slam on the run without its truth: the belief's clouds again, the same bytes
  const fs::path shared = *dir_ / "shared", slam = *dir_ / "slam";
  fs::copy(run, shared, fs::copy_options::recursive);
  fs::remove_all(shared / "truth");
  std::string out;
  ASSERT_EQ(RunSeatwin("slam " + shared.string() + " --out " + slam.string(), &out), 0) << out;
  for (const std::string& f : ScanFiles(run))
    EXPECT_TRUE(sim::ReadFile(slam / "est/laser_scanner/scans" / f) == sim::ReadFile(run / kScans / f)) << f;
}

// the true scanner's description in the file format `seatwin laser-calibrate` writes (calib/laser_scanner.json:
// studies::DescriptionToJson) loads with the key, and as the belief gives back the run without a description:
// the same calib/laser_scanner.yaml (JSON → belief → YAML round trip) and the same clouds, bit for bit
void LaserBelief::TrueDescriptionInLaserCalibratesFormatIsBackOnTheNoiseFloor() {
  const optics::LaserScannerConfig truth = ScannerOf(*truth_yaml_);
  const std::string json = studies::DescriptionToJson(truth);
  ASSERT_EQ(json.front(), '{');
  const fs::path run = RunWithBelief("true_belief", "laser_scanner.json", json);
  EXPECT_EQ(scenarios::LoadScenarioFile(*dir_ / "true_belief.yaml").sensors.laser_scanner->belief, truth);
  EXPECT_EQ(sim::ReadFile(run / "calib/laser_scanner.yaml"), sim::ReadFile(*truth_run_ / "calib/laser_scanner.yaml"));
  ASSERT_EQ(ScanFiles(run), ScanFiles(*truth_run_));
  for (const std::string& f : ScanFiles(run)) {
    EXPECT_TRUE(sim::ReadFile(run / kScans / f) == sim::ReadFile(*truth_run_ / kScans / f)) << f;
    EXPECT_TRUE(sim::ReadFile(run / kScansTruth / f) == sim::ReadFile(*truth_run_ / kScansTruth / f)) << f;
  }
}

// closed form: a belief whose principal point is Δ = 1 px off in column (cx + Δ) undistorts pixel u as the
// truth undistorts u − Δ (the normalised coordinate is (u − cx)/fx) and has the truth's laser sheets, so
// p_belief(u, v) = p_truth(u − Δ, v) = p_truth(u, v) − Δ ∂p/∂u + O(Δ²). The cloud's covariance
// Σ = J diag(σ_u², 0) Jᵀ = σ_u² (∂p/∂u)(∂p/∂u)ᵀ (row_sigma_px = 0) carries |∂p/∂u| = √tr Σ / σ_u, so every
// point moves by Δ √tr Σ / σ_u (measured: 1.003–1.018 of it over ~17000 points; ~30 mm mean)
void LaserBelief::ColumnCentreErrorMovesEveryPointByItsFirstOrderJacobian() {
  constexpr double kDeltaPx = 1.0;
  optics::LaserScannerConfig belief = ScannerOf(*truth_yaml_);
  belief.camera.cx_px += kDeltaPx;
  const fs::path run = RunWithBelief("cx_belief", "cx.yaml", scenarios::LaserDescriptionToYaml(belief));
  std::size_t matched = 0;
  double worst_ratio_error = 0.0, moved_mm = 0.0;
  for (const std::string& f : ScanFiles(*truth_run_)) {
    const sim::PlyTable t = ReadPly(*truth_run_ / kScans / f), b = ReadPly(run / kScans / f);
    // the same detection in both clouds: (image, row)
    std::map<std::pair<std::int32_t, float>, std::size_t> in_b;
    for (std::size_t j = 0; j < b.rows(); ++j) in_b[{(*b.Int("image"))[j], (*b.Float("v_px"))[j]}] = j;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const auto j = in_b.find({(*t.Int("image"))[i], (*t.Float("v_px"))[i]});
      if (j == in_b.end()) continue;
      const auto p = [&](const sim::PlyTable& c, std::size_t r) {
        return Eigen::Vector3d((*c.Float("x"))[r], (*c.Float("y"))[r], (*c.Float("z"))[r]);
      };
      const auto cov = [&](const char* c) { return static_cast<double>((*t.Float(c))[i]); };
      const double predicted = kDeltaPx * std::sqrt(cov("cov_xx") + cov("cov_yy") + cov("cov_zz")) / kColumnSigmaPx;
      const double moved = (p(b, j->second) - p(t, i)).norm();
      worst_ratio_error = std::max(worst_ratio_error, std::abs(moved / predicted - 1.0));
      moved_mm += 1e3 * moved;
      ++matched;
    }
  }
  ASSERT_GT(matched, 10000u);
  EXPECT_LT(worst_ratio_error, 0.04) << "a point moved otherwise than Δ ∂p/∂u";
  EXPECT_GT(moved_mm / static_cast<double>(matched), 10.0) << "the belief did not move the points";
}

TEST_F(LaserBelief, TriangulatesTheTruthsPixels) {
  {
    SCOPED_TRACE("a nominal belief on a miscalibrated truth");
    NominalBeliefOnAMiscalibratedTruthTriangulatesItsPixelsOffTheirTruth();
  }
  {
    SCOPED_TRACE("the true description in laser-calibrate's format");
    TrueDescriptionInLaserCalibratesFormatIsBackOnTheNoiseFloor();
  }
  {
    SCOPED_TRACE("a principal point 1 px off");
    ColumnCentreErrorMovesEveryPointByItsFirstOrderJacobian();
  }
}

// a description that cannot be the scanner's belief: a located refusal (exit 2) at file:line:col with the key,
// what was expected and what was found: another scanner (the one `seatwin laser-calibrate` calibrates by
// default, 1920 × 1200 px and every step), a failed cross-check (located at its key in the description), a
// wrong type and an out-of-range value
TEST(LaserBeliefInput, BadDescriptionsAreLocatedRefusals) {
  const fs::path dir = FreshTempDir("laser_belief_bad");
  const std::string nominal = scenarios::LaserDescriptionToYaml(ScannerOf(HoldScenario()));
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = nominal;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  // the line of `text` where `key` is
  const auto line_of = [](const std::string& text, const std::string& key) {
    const std::size_t at = text.find(key);
    return std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  };
  const std::string hold = HoldScenario();
  const int scenario_line = 1 + static_cast<int>(std::count(hold.begin(), hold.end(), '\n'));
  const struct {
    std::string file, text, expected_start;
  } cases[] = {
      {"other.json", studies::DescriptionToJson(optics::LaserScannerConfig{}),
       "s.yaml:" + std::to_string(scenario_line) +
           ":18: key 'sensors.laser_scanner.description': expected a description of the scanner's camera and scan "
           "(480 x 300 px, steps -1375..1375 every 50), found 1920 x 1200 px, steps -1375..1375 every 1 in "},
      {"cross.yaml", replaced("inner_offset_m: -0.0217638090205041", "inner_offset_m: -0.1"),
       "cross.yaml:" +
           line_of(replaced("inner_offset_m: -0.0217638090205041", "inner_offset_m: -0.1"), "inner_offset_m: -0.1") +
           ":19: key 'description.laser_port.inner_offset_m': expected > n·t_CM"},
      {"type.yaml", replaced("fx_px: 475.0", "fx_px: wide"),
       "type.yaml:" + line_of(nominal, "fx_px") + ":10: key 'camera.fx_px': expected a number, found "},
      {"range.yaml", replaced("glass_index: 1.49", "glass_index: 7.0"),
       "range.yaml:" + line_of(nominal, "glass_index") + ":16: key 'camera_port.glass_index': expected "},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / c.file) << c.text;
    std::ofstream(dir / "s.yaml") << HoldScenario() << "    description: " << (dir / c.file).string() << "\n";
    std::string out;
    EXPECT_EQ(RunSeatwinIn(dir, "validate s.yaml", &out), 2) << c.file << out;
    const std::string where = c.file.rfind("other", 0) == 0 ? "" : (dir / "").string();
    EXPECT_NE(out.find(where + c.expected_start), std::string::npos) << c.file << "\n" << out;
  }
  // the nominal description itself is valid
  std::ofstream(dir / "good.yaml") << nominal;
  std::ofstream(dir / "s.yaml") << HoldScenario() << "    description: " << (dir / "good.yaml").string() << "\n";
  std::string out;
  EXPECT_EQ(RunSeatwinIn(dir, "validate s.yaml", &out), 0) << out;
}

}  // namespace
}  // namespace seatwin::test
