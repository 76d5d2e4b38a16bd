#include "sim/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::sim {
namespace {

namespace fs = std::filesystem;

TEST(Dataset, FormatDoubleRoundTripsExactly) {
  Rng rng(1, StreamId("fmt"), 0);
  for (int i = 0; i < 1000; ++i) {
    const double v = rng.Normal() * std::pow(10.0, rng.Uniform(-12, 12));
    EXPECT_EQ(std::stod(FormatDouble(v)), v);
  }
  EXPECT_EQ(FormatDouble(0.1), "0.1");
}

TEST(Dataset, SecondsFormatIsExact) {
  EXPECT_EQ(FormatSeconds(12'000'000'500), "12.000000500");
  EXPECT_EQ(FormatSeconds(-1'500'000'000), "-1.500000000");
  EXPECT_EQ(ParseSeconds("12.000000500"), 12'000'000'500);
  EXPECT_EQ(ParseSeconds("3"), 3'000'000'000);
  EXPECT_EQ(ParseSeconds("0.1"), 100'000'000);
  EXPECT_THROW(ParseSeconds("1.2x"), InputError);
}

TEST(Dataset, NavCsvRoundTrip) {
  std::vector<DvlSample> dvl(3);
  std::vector<AhrsSample> ahrs(3);
  std::vector<DepthSample> depth(3);
  std::vector<UsblFix> usbl(3);
  for (int i = 0; i < 3; ++i) {
    Rng rng(2, StreamId("csv"), i);
    dvl[i].t_ns = i * 200'000'000;
    dvl[i].valid = i != 1;
    dvl[i].three_beam = i == 2;
    dvl[i].v_S = {rng.Normal(), rng.Normal(), rng.Normal()};
    dvl[i].altitude_m = rng.Uniform(1, 30);
    for (int b = 0; b < 4; ++b) {
      dvl[i].beam_range_m[b] = static_cast<float>(rng.Uniform(1, 40));
      dvl[i].beam_velocity_mps[b] = static_cast<float>(rng.Normal());
      dvl[i].beam_valid[b] = static_cast<std::uint8_t>(b != i);
    }
    ahrs[i] = {i * 10'000'000, {rng.Normal(), rng.Normal(), rng.Normal()}, {rng.Normal(), rng.Normal(), rng.Normal()}};
    depth[i] = {i * 1'000'000, rng.Uniform(1e5, 5e5), rng.Uniform(0, 40)};
    usbl[i] = {i * 1'000'000'000ll, i > 0,        rng.Uniform(10, 100),
               rng.Normal(),        rng.Normal(), {rng.Normal(), rng.Normal(), rng.Normal()}};
  }
  EXPECT_EQ(DvlFromCsv(DvlToCsv(dvl), "dvl.csv"), dvl);
  EXPECT_EQ(AhrsFromCsv(AhrsToCsv(ahrs), "ahrs.csv"), ahrs);
  EXPECT_EQ(DepthFromCsv(DepthToCsv(depth), "depth.csv"), depth);
  EXPECT_EQ(UsblFromCsv(UsblToCsv(usbl), "usbl.csv"), usbl);
}

TEST(Dataset, MalformedCsvNamesFileLineColumn) {
  const std::string text = "t_s,pressure_pa,depth_m\n0.000000000,101325,0\n0.100000000,abc,1\n";
  try {
    DepthFromCsv(text, "depth.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "depth.csv:3:13: key 'pressure_pa': expected a number, found 'abc'");
  }
  EXPECT_THROW(DepthFromCsv("t,p\n", "depth.csv"), InputError);
}

TEST(Dataset, PingBinaryRoundTrip) {
  std::vector<MbesPing> pings(2);
  std::vector<MbesPingTruth> truths(2);
  for (int i = 0; i < 2; ++i) {
    auto& p = pings[i];
    p.t_ns = 1000 + i;
    p.ping_index = i;
    p.sweep_index = 7;
    p.p_BS_B = {0.5, 0, 0.3};
    p.q_BS = Eigen::Quaterniond(Eigen::AngleAxisd(1.5707963, Eigen::Vector3d::UnitY()));
    for (int b = 0; b < 5; ++b) {
      p.beam_angle_rad.push_back(0.1f * b), p.range_m.push_back(10.f + b), p.valid.push_back(b % 2);
      p.intensity_db.push_back(-30.f), p.sigma_range_m.push_back(0.02f), p.sigma_angle_rad.push_back(0.01f);
    }
    auto& t = truths[i];
    t.t_ns = p.t_ns, t.ping_index = i, t.X_WB = MakePose(1, 2, 3, 0.1, 0.2, 0.3);
    t.true_range_m = {1, 2, 3}, t.hit_W = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, t.object_id = {0, -1, 2};
  }
  EXPECT_EQ(PingsFromBinary(PingsToBinary(pings), "pings.bin"), pings);
  EXPECT_EQ(PingTruthsFromBinary(PingTruthsToBinary(truths), "t.bin"), truths);
  std::string cut = PingsToBinary(pings);
  cut.resize(cut.size() - 3);
  EXPECT_THROW(PingsFromBinary(cut, "pings.bin"), InputError);
  EXPECT_THROW(PingsFromBinary("garbage!", "pings.bin"), InputError);
}

TEST(Dataset, TumAndCalibrationRoundTrip) {
  std::vector<TrajectorySample> traj(3);
  for (int i = 0; i < 3; ++i) traj[i] = {i * 10'000'000, MakePose(i, -i, 30, 0.1 * i, -0.05, 2.0 - i), {}};
  const auto back = TrajectoryFromTum(TrajectoryToTum(traj), "t.tum");
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].t_ns, traj[i].t_ns);
    EXPECT_LT(PoseDifference(back[i].X_WB, traj[i].X_WB).norm(), 1e-12);
  }
  NominalCalibration c;
  c.X_BS["mbes"] = MakePose(0.5, 0, 0.4, 0, 0, 0);
  c.assumed_sound_speed_mps = 1490.5;
  c.initial_position_W_m = {1.5, -2.0, 0.25};
  c.initial_position_sigma_m = 0.5;
  c.noise["dvl"]["velocity_mps"] = 0.002;
  EXPECT_EQ(NominalCalibrationFromJson(NominalCalibrationToJson(c), "c.json"), c);
  EXPECT_THROW(NominalCalibrationFromJson("{not json", "c.json"), InputError);
}

TEST(Dataset, RunDirectoryIsAtomic) {
  const fs::path dir = fs::temp_directory_path() / "seatwin_rundir_test";
  fs::remove_all(dir);
  {
    RunDirectory run(dir);
    run.WriteText("truth/trajectory.tum", "x\n");
    EXPECT_TRUE(fs::exists(fs::path(dir.string() + ".partial") / "truth/trajectory.tum"));
    EXPECT_FALSE(fs::exists(dir));  // not visible until committed
    run.Commit();
  }
  EXPECT_TRUE(fs::exists(dir / "truth/trajectory.tum"));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  EXPECT_FALSE(fs::exists(dir / RunDirectory::kPartialMarker));  // the marker stays out of the run
  // loading a run without a complete manifest is refused
  EXPECT_THROW(LoadDataset(dir), InputError);
  Manifest m;
  m.complete = true;
  WriteFile(dir / "manifest.json", ManifestToJson(m));
  EXPECT_NO_THROW(LoadDataset(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::sim

#include "sim/ply.h"

namespace seatwin::sim {
namespace {

TEST(Ply, RoundTripAndErrors) {
  PlyTable t;
  t.float_columns = {{"x", {1, 2, 3}}, {"y", {4, 5, 6}}, {"z", {7, 8, 9.5f}}};
  t.int_columns = {{"submap", {0, 1, -1}}};
  const std::string bytes = PlyToBinary(t, {"frame W (NED)"});
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\ncomment frame W (NED)\nelement vertex 3\n", 0), 0u);
  const PlyTable back = PlyFromBinary(bytes, "m.ply");
  EXPECT_EQ(*back.Float("z"), t.float_columns[2].second);
  EXPECT_EQ(*back.Int("submap"), t.int_columns[0].second);
  EXPECT_EQ(back.Float("w"), nullptr);
  EXPECT_THROW(PlyFromBinary(bytes.substr(0, bytes.size() - 2), "m.ply"), InputError);
  EXPECT_THROW(PlyFromBinary("hello", "m.ply"), InputError);
}

}  // namespace
}  // namespace seatwin::sim
