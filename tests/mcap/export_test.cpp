// The export's new topics against closed forms and Monte Carlo (GPS latitude/longitude against the published
// lengths of a degree on WGS-84; the detections' Cartesian covariance against samples of the polar
// measurement), and the streamed readers' located errors in later blocks of a long file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "mcap/cdr.h"
#include "mcap/export.h"
#include "mcap/export_topics.h"
#include "mcap/run_readers.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "test_utils/cli.h"

namespace seatwin::mcap {
namespace {

namespace fs = std::filesystem;

// The length of one degree of latitude and of longitude on WGS-84 (the tabulated values, e.g. in the
// Wikipedia article "Latitude", §"Length of a degree of latitude"): 110 574 m and 111 320 m at the equator,
// 111 412 m and 55 800 m at 60°. One metre north/east must move latitude/longitude by 1/that.
TEST(McapGps, DegreeLengthsMatchThePublishedWgs84Values) {
  struct Row {
    double latitude_deg, lat_degree_m, lon_degree_m;
  };
  for (const Row& r : {Row{0.0, 110574.0, 111320.0}, Row{60.0, 111412.0, 55800.0}}) {
    const GeodeticOrigin o{r.latitude_deg, 10.0, 0.0};
    const Eigen::Vector2d north = GeodeticFromNed(o, 1000.0, 0.0), east = GeodeticFromNed(o, 0.0, 1000.0);
    EXPECT_NEAR(1000.0 / (north.x() - r.latitude_deg), r.lat_degree_m, 1.0) << r.latitude_deg;
    EXPECT_DOUBLE_EQ(north.y(), 10.0);
    EXPECT_NEAR(1000.0 / (east.y() - 10.0), r.lon_degree_m, 1.0) << r.latitude_deg;
    EXPECT_DOUBLE_EQ(east.x(), r.latitude_deg);
  }
}

// A GPS dropout is NO_FIX with NaN position; a fix is FIX with the horizontal σ² on the diagonal
TEST(McapGps, FixAndDropoutMessages) {
  sim::GpsFix fix{2'500'000'000, true, {100.0, -50.0}}, lost{3'000'000'000, false, {0.0, 0.0}};
  for (const auto& [f, valid] : {std::pair{fix, true}, std::pair{lost, false}}) {
    const std::string message = GpsMessage(f, GeodeticOrigin{}, 1.5);
    CdrReader r(message);
    const ros2::Header h = ros2::GetHeader(&r);
    EXPECT_EQ(h.stamp_ns, f.t_ns);
    EXPECT_EQ(h.frame_id, "gps");
    EXPECT_EQ(r.Get<std::int8_t>(), valid ? 0 : -1);
    EXPECT_EQ(r.Get<std::uint16_t>(), 1u);  // SERVICE_GPS
    const double lat = r.Get<double>(), lon = r.Get<double>(), alt = r.Get<double>();
    EXPECT_EQ(std::isfinite(lat), valid);
    EXPECT_EQ(std::isfinite(lon), valid);
    EXPECT_TRUE(std::isnan(alt));  // horizontal fixes
    if (valid) {
      EXPECT_NEAR(lat, 100.0 / 110574.27, 1e-8);
    }
    double cov[9];
    for (double& c : cov) c = r.Get<double>();
    EXPECT_EQ(cov[0], valid ? 2.25 : 0.0);
    EXPECT_EQ(cov[4], valid ? 2.25 : 0.0);
    EXPECT_EQ(r.Get<std::uint8_t>(), valid ? 2u : 0u);
  }
}

// P_g = J P_δ Jᵀ against the sample covariance of g = r·[sin β, cos β] for (r, β) drawn from N(δ, P_δ)
TEST(McapDetections, CartesianCovarianceMatchesMonteCarloOfThePolarMeasurement) {
  struct Beam {
    double r, b, sr, sb;
  };
  const int n = 200000;
  for (const Beam& beam : {Beam{20.0, -1.0, 0.05, 0.003}, Beam{35.0, 0.3, 0.02, 0.01}, Beam{50.0, 1.2, 0.1, 0.002}}) {
    double sy = 0, sz = 0, syy = 0, szz = 0, syz = 0;
    for (int k = 0; k < n; ++k) {
      sim::Rng rng(7, sim::StreamId("mcap.test.detections"), k);
      const double r = beam.r + beam.sr * rng.Normal(), b = beam.b + beam.sb * rng.Normal();
      const double y = r * std::sin(b), z = r * std::cos(b);
      sy += y, sz += z, syy += y * y, szz += z * z, syz += y * z;
    }
    const double my = sy / n, mz = sz / n;
    const Eigen::Matrix2d P = DetectionCovarianceYz(beam.r, beam.b, beam.sr, beam.sb);
    // the sample variances carry a relative standard error of √(2/n) ≈ 0.3 %; allow 2 %
    EXPECT_NEAR(syy / n - my * my, P(0, 0), 0.02 * P(0, 0)) << beam.b;
    EXPECT_NEAR(szz / n - mz * mz, P(1, 1), 0.02 * P(1, 1)) << beam.b;
    EXPECT_NEAR(syz / n - my * mz, P(0, 1), 0.02 * std::sqrt(P(0, 0) * P(1, 1))) << beam.b;
  }
}

// one cloud per ping holding only its valid beams, stamped and framed as the ping
TEST(McapDetections, OnlyTheValidBeams) {
  sim::MbesPing p;
  p.t_ns = 1'250'000'000;
  p.beam_angle_rad = {-0.5f, 0.0f, 0.5f};
  p.range_m = {10.0f, 0.0f, 12.0f};
  p.valid = {1, 0, 1};
  p.intensity_db = p.sigma_range_m = p.sigma_angle_rad = {0.1f, 0.0f, 0.1f};
  const std::string message = PingDetections(p);
  CdrReader r(message);
  const ros2::Header h = ros2::GetHeader(&r);
  EXPECT_EQ(h.stamp_ns, p.t_ns);
  EXPECT_EQ(h.frame_id, "mbes");
  EXPECT_EQ(r.Get<std::uint32_t>(), 1u);  // height
  EXPECT_EQ(r.Get<std::uint32_t>(), 2u);  // width: beams 0 and 2
}

// a malformed row deep in a long file (a later block of the streamed reader) keeps its file line
TEST(McapRunReaders, ErrorsInALaterBlockKeepTheirFileLine) {
  const fs::path dir = test::FreshTempDir("mcap_run_readers");
  std::vector<sim::DepthSample> samples(30000);
  for (std::size_t i = 0; i < samples.size(); ++i)
    samples[i] = {static_cast<sim::TimeNs>(i) * 10'000'000, 101325.0, 0.0};
  std::string text = sim::DepthToCsv(samples);
  ASSERT_GT(text.size(), 2 * kBlockBytes);  // (the error is beyond the first block)
  const std::size_t line_15001 = [&] {
    std::size_t at = 0;
    for (int k = 1; k < 15001; ++k) at = text.find('\n', at) + 1;
    return at;
  }();
  std::string bad;
  bad.append(text, 0, line_15001).append(1, 'x').append(text, text.find(',', line_15001), std::string::npos);
  sim::WriteFile(dir / "bad.csv", bad);
  TextRecords<sim::DepthSample> reader(dir / "bad.csv", sim::DepthFromCsv, true);
  try {
    while (reader.Next()) {
    }
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    EXPECT_EQ(e.where().file, (dir / "bad.csv").string());
    EXPECT_EQ(e.where().line, 15001) << e.what();
  }
  // a time that goes back exactly at a block boundary (each block is increasing: only the reader sees it)
  const std::size_t header = text.find('\n') + 1, end_of_first = text.rfind('\n', header + kBlockBytes - 1);
  const auto row = static_cast<std::size_t>(std::count(text.begin() + header, text.begin() + end_of_first + 1, '\n'));
  std::vector<sim::DepthSample> back = samples;
  for (std::size_t i = row; i < back.size(); ++i) back[i].t_ns -= 100'000'000'000;
  sim::WriteFile(dir / "back.csv", sim::DepthToCsv(back));
  TextRecords<sim::DepthSample> reader2(dir / "back.csv", sim::DepthFromCsv, true);
  std::size_t read = 0;
  try {
    while (reader2.Next()) ++read;
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    EXPECT_EQ(e.where().line, static_cast<int>(row) + 2) << e.what();  // (line 1 is the header)
    EXPECT_EQ(read, row);
  }
  // and the whole good file reads back record for record
  sim::WriteFile(dir / "good.csv", text);
  TextRecords<sim::DepthSample> reader3(dir / "good.csv", sim::DepthFromCsv, true);
  std::size_t i = 0;
  while (reader3.Next()) EXPECT_EQ(reader3.Current().t_ns, samples[i++].t_ns);
  EXPECT_EQ(i, samples.size());
}

}  // namespace
}  // namespace seatwin::mcap
