// The GPS and laser-scanner dataset files (sim/sensor_streams.h): they read back to the records written,
// bit for bit, and malformed files are refused with the file named.
#include "sim/sensor_streams.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/error.h"

namespace seatwin::sim {
namespace {

TEST(SensorStreams, GpsFixesRoundTripExactly) {
  std::vector<GpsFix> fixes(3);
  fixes[0] = {1'000'000'001, true, {0.1, -2.0 / 3.0}};
  fixes[1] = {2'000'000'000, false, {0.0, 0.0}};
  fixes[2] = {3'500'000'000, true, {1e6 + 1.0 / 7.0, -1e-9}};
  const std::string text = GpsToCsv(fixes);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,valid,x_W_m,y_W_m");
  EXPECT_EQ(GpsFromCsv(text, "gps.csv"), fixes);
  EXPECT_THROW(GpsFromCsv("t_s,valid,x_W_m\n", "gps.csv"), InputError);
  try {
    GpsFromCsv(text + "4.0,1,x,2\n", "sensors/gps/gps.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors/gps/gps.csv:5:7: key 'x_W_m'"), std::string::npos) << e.what();
  }
}

TEST(SensorStreams, LaserStripesRoundTripExactly) {
  std::vector<LaserStripes> records(2);
  records[0] = {12'000'000'000, 7, 1, -1250, {10.25f, 11.5f}, {3.0f, 4.0f}, {512.0f, 77.0f}};
  records[1] = {12'040'000'000, 8, 1, -1225, {}, {}, {}};  // a step with no detection stays a record
  const std::string bytes = LaserStripesToBinary(records);
  EXPECT_EQ(bytes.substr(0, 7), "SWLSTR1");
  EXPECT_EQ(LaserStripesFromBinary(bytes, "stripes.bin"), records);
  EXPECT_THROW(LaserStripesFromBinary(bytes.substr(0, bytes.size() - 3), "stripes.bin"), InputError);
  EXPECT_THROW(LaserStripesFromBinary("SWPING1" + std::string(1, '\0'), "stripes.bin"), InputError);
  // a record out of order, a non-finite pixel, a count beyond the file: refused, the field named
  const auto refused = [&](std::vector<LaserStripes> bad, const std::string& what) {
    try {
      LaserStripesFromBinary(LaserStripesToBinary(bad), "stripes.bin");
      ADD_FAILURE() << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::vector<LaserStripes> swapped = {records[1], records[0]};
  refused(swapped, "(record 1): key 't_ns'");
  std::vector<LaserStripes> nan = records;
  nan[0].v_px[1] = std::nanf("");
  refused(nan, "key 'v_px[1]': expected a finite number");
  std::string cut = LaserStripesToBinary(records);
  cut[8 + 8 + 8 + 4 + 4] = '\x7f';  // record 0's count n, now beyond the file
  try {
    LaserStripesFromBinary(cut, "stripes.bin");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the file is truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace seatwin::sim
