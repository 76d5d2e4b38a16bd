// The laser camera's images in a run (sensors.laser_scanner.images; docs/dataset.md, "laser images"): every
// N-th image is the full frame the detector saw — re-running the row-peak detector on the PNG finds the run's
// detections (stripes.bin) on the same rows at the same columns, and the pixels away from the stripe carry the
// sensor's noise (not the band's constant padding); the same bytes at 1 and 2 threads (off by default:
// tests/integration/laser_records_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "mcap/laser_images.h"
#include "scenarios/laser_offline.h"
#include "sensors/laser/laser_image.h"
#include "sim/dataset.h"
#include "sim/sensor_streams.h"
#include "test_utils/cli.h"
#include "test_utils/laser_hold_scenario.h"

namespace seatwin::mcap {
namespace {

namespace fs = std::filesystem;

// the vehicle holds station 2.5 m over the default tank's floor objects, the scanner looking down
const std::string kScenario = test::LaserHoldScenario("laser_images", "1.2");  // test_utils/laser_hold_scenario.h

TEST(LaserImages, EveryNthImageIsTheFullFrameTheDetectorSawTheSameAtAnyThreadCount) {
  const fs::path dir = test::FreshTempDir("laser_images"), two = dir / "two", one = dir / "one";
  std::ofstream(dir / "laser.yaml") << kScenario << "    images: {every_n_steps: 7}\n";
  std::string out;
  ASSERT_EQ(
      test::RunSeatwin("run " + (dir / "laser.yaml").string() + " --quiet --threads 2 --out " + two.string(), &out), 0)
      << out;
  ASSERT_EQ(
      test::RunSeatwin("run " + (dir / "laser.yaml").string() + " --quiet --threads 1 --out " + one.string(), &out), 0)
      << out;
  EXPECT_EQ(test::DiffRunDirs(two, one), std::vector<std::string>{});
  const auto records = sim::LaserStripesFromBinary(sim::ReadFile(two / "sensors/laser_scanner/stripes.bin"), "stripes");
  const auto config = scenarios::LaserDescriptionFromYaml(sim::ReadFile(two / "calib/laser_scanner.yaml"), "yaml");
  const auto index = ReadLaserImageIndex(two / "sensors/laser_scanner/images/index.csv");
  ASSERT_EQ(records.size(), 31u);  // 1.2 s at 25 Hz, both ends
  ASSERT_EQ(index.size(), 5u);     // images 0, 7, …, 28
  const sensors::laser::PeakDetector detector = sensors::laser::PeakDetectorFromName(config.triangulation.detector);
  std::size_t detections = 0;
  for (std::size_t k = 0; k < index.size(); ++k) {
    const LaserImageEntry& e = index[k];
    ASSERT_EQ(e.image_index, 7 * k);
    const sim::LaserStripes& r = records[e.image_index];
    EXPECT_EQ(e.t_ns, r.t_ns);
    EXPECT_EQ(e.scan_index, r.scan_index);
    EXPECT_EQ(e.step, r.step);
    const Mono16Image png = ReadMono16Png(two / "sensors/laser_scanner/images" / e.file);
    ASSERT_EQ(png.width, config.camera.width_px);
    ASSERT_EQ(png.height, config.camera.height_px);
    sensors::laser::LaserImage image{png.width, png.height, std::vector<float>(png.value.begin(), png.value.end())};
    // the detector on the full frame finds the band's detections (laser_image.h: equal unless a background-only
    // pixel outside the band is a row's maximum, a > 6σ event)
    std::map<int, double> found;
    for (int row = 0; row < image.height; ++row) {
      const auto p = sensors::laser::DetectRowPeak(image, row, detector, config.triangulation.detection_threshold_dn);
      if (p.valid) found[row] = p.column_px;
    }
    ASSERT_EQ(found.size(), r.pixel_count()) << e.file;
    for (std::size_t i = 0; i < r.pixel_count(); ++i) {
      const int row = static_cast<int>(r.v_px[i]);
      ASSERT_TRUE(found.count(row)) << e.file << " row " << row;
      EXPECT_EQ(static_cast<float>(found[row]), r.u_px[i]) << e.file << " row " << row;
    }
    detections += r.pixel_count();
    // the rows' 16-px left ends (background only): shot and read noise, not one constant padding value
    std::vector<std::uint16_t> ends;
    for (int v = 0; v < image.height; ++v)
      for (int u = 0; u < 16; ++u) ends.push_back(png.value[static_cast<std::size_t>(v) * png.width + u]);
    const auto [lo, hi] = std::minmax_element(ends.begin(), ends.end());
    EXPECT_GE(*hi - *lo, 3) << e.file << ": a background without noise";
  }
  EXPECT_GT(detections, 500u);
}

}  // namespace
}  // namespace seatwin::mcap
