// Every member of the closed sensor set in one run (scenarios/reference/all_sensors_short.yaml): one stream
// folder per sensor, each read back by its dataset reader (docs/dataset.md), the laser's records one per
// mirror step with their truth apart, and `seatwin slam` on the run gives the run's estimates.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/dataset.h"
#include "sim/sensor_streams.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

TEST(AllSensors, EverySensorWritesItsStreamFolderAndReadsBack) {
  const fs::path dir = FreshTempDir("all_sensors");
  std::string out;
  ASSERT_EQ(RunSeatwin("run " + (SourceDir() / "scenarios/reference/all_sensors_short.yaml").string() +
                           " --quiet --threads 2 --out " + (dir / "run").string(),
                       &out),
            0)
      << out;
  const fs::path run = dir / "run";
  // one folder per member of the closed set, nothing else
  std::vector<std::string> folders;
  for (const auto& e : fs::directory_iterator(run / "sensors")) folders.push_back(e.path().filename().string());
  std::sort(folders.begin(), folders.end());
  EXPECT_EQ(folders, (std::vector<std::string>{"ahrs", "depth", "dvl", "gps", "laser_scanner", "mbes", "usbl"}));
  for (const char* truth : {"ahrs_truth.csv", "depth_truth.csv", "dvl_truth.csv", "usbl_truth.csv", "gps_truth.csv",
                            "mbes_truth.bin", "laser_scanner_truth.csv", "laser_scanner_pixels.csv"})
    EXPECT_TRUE(fs::exists(run / "truth" / truth)) << truth;
  // the measurements as an estimator reads them
  const sim::Dataset data = sim::LoadDataset(run);
  EXPECT_FALSE(data.ahrs.empty() || data.depth.empty() || data.dvl.empty() || data.usbl.empty() || data.pings.empty());
  const auto gps = sim::GpsFromCsv(sim::ReadFile(run / "sensors/gps/gps.csv"), "gps.csv");
  ASSERT_EQ(gps.size(), 61u);      // 1 Hz over 60 s, from t = 0
  EXPECT_TRUE(gps.front().valid);  // at the surface
  EXPECT_FALSE(gps.back().valid);  // dived
  const auto stripes = sim::LaserStripesFromBinary(sim::ReadFile(run / "sensors/laser_scanner/stripes.bin"),
                                                   "stripes.bin");
  ASSERT_EQ(stripes.size(), 181u);  // one record per mirror step: 3 Hz over 60 s
  std::size_t pixels = 0;
  for (std::size_t i = 0; i < stripes.size(); ++i) {
    EXPECT_EQ(stripes[i].image_index, i);
    pixels += stripes[i].pixel_count();
  }
  EXPECT_GT(pixels, 10000u);  // the seabed seen at 3 m altitude
  // the belief names every sensor's mount
  const auto calib = sim::NominalCalibrationFromJson(sim::ReadFile(run / "calib/nominal.json"), "nominal.json");
  for (const char* name : {"ahrs", "depth", "dvl", "usbl", "gps", "mbes", "laser_scanner"})
    EXPECT_EQ(calib.X_BS.count(name), 1u) << name;
  // the offline SLAM reads the run (the streams it does not use included) and agrees with it
  ASSERT_EQ(RunSeatwin("slam " + run.string() + " --out " + (dir / "slam").string(), &out), 0) << out;
  EXPECT_EQ(sim::ReadFile(dir / "slam/est/dr.tum"), sim::ReadFile(run / "est/dr.tum"));
  EXPECT_EQ(sim::ReadFile(dir / "slam/est/slam.tum"), sim::ReadFile(run / "est/slam.tum"));
}

}  // namespace
}  // namespace seatwin::test
