// The laser scanner's records end to end (docs/dataset.md, "laser scan clouds"): `seatwin run` writes one cloud
// per scan (the same files at 1 and 2 threads) triangulated from the recorded stripe pixels with the scanner's belief,
// and `seatwin slam` on the run — with its truth/ removed — triangulates the recorded pixels again from calib/ and
// stripes.bin alone and writes the same bytes; without the description it refuses the dataset (exit 2, naming the
// file).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sim/dataset.h"
#include "sim/ply.h"
#include "test_utils/cli.h"
#include "test_utils/laser_hold_scenario.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

// the vehicle holds station 2.5 m over the default tank's floor objects, the scanner looking down: three
// scans of 56 steps at 25 Hz, with the navigation sensors that `seatwin slam` reads
const std::string kScenario = test::LaserHoldScenario("laser_records", "7.0");  // test_utils/laser_hold_scenario.h

std::vector<fs::path> Files(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(LaserRecords, SlamRetriangulatesTheRecordedPixelsToTheRunsCloudsBitForBitAtAnyThreadCount) {
  const fs::path dir = FreshTempDir("laser_records"), run = dir / "run";
  std::ofstream(dir / "laser.yaml") << kScenario;
  std::string out;
  ASSERT_EQ(RunSeatwin("run " + (dir / "laser.yaml").string() + " --quiet --threads 2 --out " + run.string(), &out), 0)
      << out;
  const std::vector<fs::path> scans = Files(run / "sensors/laser_scanner/scans");
  ASSERT_GE(scans.size(), 3u);
  EXPECT_EQ(Files(run / "truth/laser_scanner_scans"), scans);
  EXPECT_FALSE(fs::exists(run / "sensors/laser_scanner/images")) << "images are off by default";
  // each cloud has points, its truth the same rows; the points lie within a few mm of the true ones
  std::size_t points = 0;
  double worst_m = 0.0;
  for (const fs::path& f : scans) {
    const auto cloud = sim::PlyFromBinary(sim::ReadFile(run / "sensors/laser_scanner/scans" / f), f.string());
    const auto truth = sim::PlyFromBinary(sim::ReadFile(run / "truth/laser_scanner_scans" / f), f.string());
    ASSERT_EQ(cloud.rows(), truth.rows());
    points += cloud.rows();
    for (std::size_t n = 0; n < cloud.rows(); ++n) {
      if ((*truth.Int("object_id"))[n] < 0) continue;
      const Eigen::Vector3d d((*cloud.Float("x"))[n] - (*truth.Float("true_x"))[n],
                              (*cloud.Float("y"))[n] - (*truth.Float("true_y"))[n],
                              (*cloud.Float("z"))[n] - (*truth.Float("true_z"))[n]);
      worst_m = std::max(worst_m, d.norm());
    }
  }
  EXPECT_GT(points, 3000u);
  EXPECT_LT(worst_m, 0.05) << "a point far from its true one: the record and the cloud disagree";
  {
    SCOPED_TRACE("without a multibeam, the DR at the laser images and the scans placed with it are scored");
    const auto metrics = nlohmann::json::parse(sim::ReadFile(run / "metrics.json"));
    ASSERT_TRUE(metrics.contains("dr.ate_rmse_m") && metrics.contains("dr.cells")) << metrics.dump();
    // still for 7 s: the DR stays within centimetres, and the DR map on the true surfaces (a wrong frame or
    // mount in p_W = (X_WB ⊕ X_BS)·p_C would put the points decimetres to metres off)
    EXPECT_LT(metrics["dr.ate_rmse_m"].get<double>(), 0.05);
    EXPECT_GT(metrics["dr.cells"].get<double>(), 4.0);
    EXPECT_LT(metrics["dr.map_to_truth_median_m"].get<double>(), 0.02);
    EXPECT_TRUE(fs::exists(run / "est/dr_map.ply") && fs::exists(run / "est/dr.tum"));
  }
  // the same run on one thread: every file the same (the clouds are triangulated per pixel, index-owned)
  ASSERT_EQ(
      RunSeatwin("run " + (dir / "laser.yaml").string() + " --quiet --threads 1 --out " + (dir / "one").string(), &out),
      0)
      << out;
  EXPECT_EQ(DiffRunDirs(run, dir / "one"), std::vector<std::string>{});
  // seatwin slam on the run without its truth: the same bytes
  const fs::path shared = dir / "shared", slam = dir / "slam";
  fs::copy(run, shared, fs::copy_options::recursive);
  fs::remove_all(shared / "truth");
  ASSERT_EQ(RunSeatwin("slam " + shared.string() + " --out " + slam.string(), &out), 0) << out;
  EXPECT_EQ(Files(slam / "est/laser_scanner/scans"), scans);
  for (const fs::path& f : scans)
    EXPECT_TRUE(sim::ReadFile(slam / "est/laser_scanner/scans" / f) ==
                sim::ReadFile(run / "sensors/laser_scanner/scans" / f))
        << f << " differs";
  // and the same trajectories (DR, and the laser SLAM's when it ran), byte for byte
  std::size_t trajectories = 0;
  for (const auto& e : fs::directory_iterator(run / "est")) {
    if (e.path().extension() != ".tum") continue;
    ++trajectories;
    const fs::path mine = slam / "est" / e.path().filename();
    ASSERT_TRUE(fs::exists(mine)) << mine;
    EXPECT_TRUE(sim::ReadFile(mine) == sim::ReadFile(e.path())) << e.path().filename() << " differs";
  }
  EXPECT_GE(trajectories, 1u);
  // the belief is what it triangulates with: without the description, a located refusal
  fs::remove(shared / "calib/laser_scanner.yaml");
  EXPECT_EQ(RunSeatwin("slam " + shared.string() + " --out " + (dir / "slam2").string(), &out), 2) << out;
  EXPECT_NE(out.find("laser_scanner.yaml"), std::string::npos) << out;
}

// `seatwin eval` scores a laser run's maps as `seatwin run` did: #Cells on the laser grid (0.05 m, the 0.5 m count as
// *.cells_0.5m) and no bathymetric CBEE (it wrote the 0.5 m count over dr.cells and added dr.cbee before)
TEST(LaserRecords, EvalRescoresALaserRunsMapsAsTheRunDid) {
  const fs::path dir = FreshTempDir("laser_eval"), run = dir / "run";
  std::string out;
  ASSERT_EQ(RunScenarioText(dir, kScenario, run, &out), 0) << out;
  const auto Metrics = [&] { return nlohmann::json::parse(std::ifstream(run / "metrics.json")); };
  const nlohmann::json before = Metrics();
  ASSERT_TRUE(before.contains("dr.cells") && before.contains("dr.cells_0.5m")) << before.dump();
  ASSERT_NE(before["dr.cells"], before["dr.cells_0.5m"]) << "the two grids must differ for the check to mean anything";
  ASSERT_EQ(RunSeatwin("eval " + run.string(), &out), 0) << out;
  const nlohmann::json after = Metrics();
  for (const char* k : {"dr.cells", "dr.cells_0.5m", "slam.cells", "slam.cells_0.5m"}) {
    if (before.contains(k)) {
      EXPECT_EQ(after.value(k, -1.0), before[k].get<double>()) << k;
    }
  }
  EXPECT_EQ(after.contains("dr.cbee"), before.contains("dr.cbee"));
}

// sensors.laser_scanner.images (the camera's images in the run, off by default): a bad value is a located
// refusal (exit 2) naming its key
TEST(LaserRecords, BadImageSettingsAreLocatedRefusals) {
  const fs::path dir = FreshTempDir("laser_images_bad");
  const struct {
    const char* lines;
    const char* key;
  } cases[] = {
      {"    images: {every_n_steps: 0}\n", "sensors.laser_scanner.images.every_n_steps"},
      {"    images: {format: jpg}\n", "sensors.laser_scanner.images.format"},
      {"    images: {}\n    imaging: {adc_bits: 20}\n", "sensors.laser_scanner.images"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / "bad.yaml") << kScenario << c.lines;
    std::string out;
    EXPECT_EQ(RunSeatwin("validate " + (dir / "bad.yaml").string(), &out), 2) << c.lines << out;
    EXPECT_NE(out.find(c.key), std::string::npos) << c.lines << out;
    EXPECT_NE(out.find("bad.yaml:"), std::string::npos) << c.lines << out;
  }
  // the same settings valid: 16-bit DN, every 5th image
  std::ofstream(dir / "good.yaml") << kScenario << "    images: {every_n_steps: 5}\n    imaging: {adc_bits: 16}\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + (dir / "good.yaml").string(), &out), 0) << out;
}

}  // namespace
}  // namespace seatwin::test
