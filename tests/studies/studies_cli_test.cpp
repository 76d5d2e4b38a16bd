// The studies through `seatwin` (forwarded to seatwin-study): their options and the files they write —
// the laser demo scan's float64 PLY (read back with sim/ply), its images and wall CSVs, and the sigma
// study's CSVs; the figures when Debian's python3-matplotlib is there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/dataset.h"
#include "sim/ply.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

bool HaveMatplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0; }

TEST(StudiesCli, LaserScanWritesAFloat64CloudWithTruthImagesAndWallCsvs) {
  const fs::path dir = FreshTempDir("study_laser_scan");
  std::string out;
  ASSERT_EQ(RunSeatwin("laser-scan --lines 3 --out " + dir.string(), &out), 0) << out;
  EXPECT_NE(out.find("mean |z - wall|"), std::string::npos) << out;
  const sim::PlyTable t = sim::PlyFromBinary(sim::ReadFile(dir / "scan.ply"), "scan.ply");
  ASSERT_GT(t.rows(), 1000u);
  for (const char* c : {"x", "y", "z", "u", "v", "intensity", "true_x", "true_y", "true_z", "column_error_px"})
    ASSERT_NE(t.Double(c), nullptr) << c;
  for (const char* c : {"step", "line", "object_id"}) ASSERT_NE(t.Int(c), nullptr) << c;
  // the wall (object 0) is at z = 1 m, the ball (object 1) in front of it; truth and point agree to < 1 mm
  int wall = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double err = std::hypot((*t.Double("x"))[i] - (*t.Double("true_x"))[i],
                                  (*t.Double("y"))[i] - (*t.Double("true_y"))[i],
                                  (*t.Double("z"))[i] - (*t.Double("true_z"))[i]);
    if ((*t.Int("object_id"))[i] != 0 || !(std::abs((*t.Double("column_error_px"))[i]) < 1.0)) continue;
    ++wall;
    EXPECT_NEAR((*t.Double("true_z"))[i], 1.0, 1e-9) << i;
    EXPECT_LT(err, 1e-3) << i;
    EXPECT_LE((*t.Int("line"))[i], 2) << i;
  }
  EXPECT_GT(wall, 1000);
  for (const char* f :
       {"laser_image_0.exr", "laser_image_0.png", "laser_image_1.exr", "laser_wall_cone.csv", "laser_wall_plane.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  if (HaveMatplotlib()) {
    for (const char* f : {"laser_wall_cone.png", "laser_wall_plane.png"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  fs::remove_all(dir);
}

TEST(StudiesCli, ConeStudyStatesTheLawAndItsFittedCoefficientBesideThePerPointValues) {
  const fs::path dir = FreshTempDir("study_cone");
  std::string out;
  ASSERT_EQ(RunSeatwin("cone-study --out " + dir.string(), &out), 0) << out;
  EXPECT_NE(out.find("law: cone worst = k * apex spread * sin(gamma)"), std::string::npos) << out;
  const nlohmann::json j = nlohmann::json::parse(sim::ReadFile(dir / "cone_study.json"));
  const auto& a = j.at("a");
  const double kappa = a.at("law_coefficient_fit").get<double>();
  EXPECT_EQ(a.at("law_fit_points").get<int>(), 22);  // 1, 2, …, 22°
  // the fitted κ lies within the per-point values it summarises, each of which stays in the file
  EXPECT_GE(kappa, a.at("law_coefficient_min").get<double>());
  EXPECT_LE(kappa, a.at("law_coefficient_max").get<double>());
  int per_point = 0;
  for (const auto& f : a.at("fits"))
    if (f.at("gamma_deg").get<double>() >= 1.0) {
      ++per_point;
      EXPECT_NEAR(f.at("law_coefficient").get<double>(), kappa, 0.05 * kappa) << f.dump();
    }
  EXPECT_EQ(per_point, 22);
  EXPECT_NE(a.at("worst_errors_are_of").get<std::string>().find("least-squares"), std::string::npos);
  fs::remove_all(dir);
}

TEST(StudiesCli, SigmaStudyWritesItsCsvsAndFigure) {
  const fs::path dir = FreshTempDir("study_sigma");
  std::string out;
  ASSERT_EQ(RunSeatwin("mbes sigma-study --pings 10 --beams 16 --threads 1 --out " + dir.string(), &out), 0) << out;
  EXPECT_NE(out.find("worst |reported/measured - 1|"), std::string::npos) << out;
  EXPECT_GT(fs::file_size(dir / "mbes_sigma_vs_grazing.csv"), 100u);
  EXPECT_GT(fs::file_size(dir / "mbes_sigma_vs_grazing_binned.csv"), 100u);
  EXPECT_EQ(fs::exists(dir / "mbes_sigma_vs_grazing.png"), HaveMatplotlib());
  // bad input stays bad input through the forwarding
  EXPECT_EQ(RunSeatwin("mbes sigma-study --pings 3 --out " + dir.string(), &out), 2) << out;
  EXPECT_NE(out.find("--pings >= 10"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::test
