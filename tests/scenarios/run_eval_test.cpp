// Writing and scoring a run's estimates (scenarios/run_eval.h): what is written reads back as `AsWritten`,
// the metrics do not depend on the thread count; and the dataset's text formats (TUM, CSV numbers).
#include "scenarios/run_eval.h"

#include <gtest/gtest.h>

#include <iomanip>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/evaluation.h"
#include "render/ray_scene.h"
#include "scenes/seabed.h"
#include "sim/csv.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::scenarios {
namespace {

// the TUM reader of the dataset before its fast path (istream parsing), kept as the reference
std::vector<sim::TrajectorySample> ReferenceTum(const std::string& text) {
  std::vector<sim::TrajectorySample> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string t;
    double v[7];
    ls >> t;
    for (double& x : v) ls >> x;
    if (!ls) throw std::runtime_error("bad row");
    sim::TrajectorySample s;
    s.t_ns = sim::ParseSeconds(t);
    s.X_WB = sim::FromPositionQuaternion({v[0], v[1], v[2]}, Eigen::Quaterniond(v[6], v[3], v[4], v[5]));
    out.push_back(s);
  }
  return out;
}

TEST(DatasetText, TumReaderMatchesTheIstreamReaderOnUnusualRows) {
  const std::string text =
      "# t x y z qx qy qz qw\n"
      "-1.25 7 8 9 0 0 1 0\n"  // negative time
      "1.5 1 2 3 0 0 0 1\n"
      "\n"
      "  2.000000001\t1e-3 -2.5E+2 3 0.1 -0.2 0.3 0.9\n"
      "3.1234567895 0.1 0.2 0.3 0 0 0 1\n"  // a 10th decimal: rounded
      "4 1 2 3 0 0 0 1\n"                   // no decimal point
      "5.0 +1 2 3 0 0 0 1\n"                // explicit plus sign
      "6.0 1 2 3 0 0 0 1 trailing words\n"
      "7.0 1 2 3 0 0 0 1\r\n"  // CRLF
      "8.0 123456789.123456789 -0 1e-300 0 0 0 1\n"
      "9.000000000 0.30000000000000004 2 3 0 0 0 1";  // no final newline
  const auto fast = sim::TrajectoryFromTum(text, "test.tum");
  const auto ref = ReferenceTum(text);
  ASSERT_EQ(fast.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(fast[i].t_ns, ref[i].t_ns) << i;
    EXPECT_EQ(fast[i].X_WB, ref[i].X_WB) << i;
  }
  EXPECT_THROW(sim::TrajectoryFromTum("1.0 1 2 3\n", "short.tum"), sim::InputError);
  EXPECT_THROW(sim::TrajectoryFromTum("1.0x 1 2 3 0 0 0 1\n", "time.tum"), sim::InputError);
}

TEST(DatasetText, TumRoundTripOfRandomPosesMatchesTheIstreamReader) {
  std::vector<sim::TrajectorySample> t;
  sim::Rng rng(3, sim::StreamId("tum"), 0);
  for (int i = 0; i < 2000; ++i)
    t.push_back({static_cast<sim::TimeNs>(i) * 12'345'679ll,
                 sim::MakePose(1e3 * rng.Normal(), rng.Normal(), 1e-4 * rng.Normal(), rng.Normal(), 0.5 * rng.Normal(),
                               3 * rng.Normal()),
                 sim::Vector6d::Zero()});
  const std::string text = sim::TrajectoryToTum(t);
  const auto fast = sim::TrajectoryFromTum(text, "t.tum");
  const auto ref = ReferenceTum(text);
  ASSERT_EQ(fast.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(fast[i].t_ns, t[i].t_ns);
    EXPECT_EQ(fast[i].X_WB, ref[i].X_WB);
  }
}

TEST(DatasetText, CsvWriterWritesTheDatasetNumberFormats) {
  sim::CsvWriter w("a,b,c");
  const std::vector<sim::TimeNs> times = {0, 1, 999'999'999, 1'000'000'000, -1, -1'500'000'000, 123'456'789'012'345};
  const std::vector<double> nums = {0.0, -0.0, 0.1, 1e-300, -2.5e300, NAN, INFINITY, -INFINITY, 1.0 / 3.0};
  std::string expected = "a,b,c\n";
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double v = nums[i % nums.size()];
    w.Time(times[i]).Num(v).Int(-static_cast<long long>(i) * 1'000'000'007ll).EndRow();
    expected += sim::FormatSeconds(times[i]) + "," + sim::FormatDouble(v) + "," +
                std::to_string(-static_cast<long long>(i) * 1'000'000'007ll) + "\n";
  }
  for (double v : nums) w.Num(v);
  w.EndRow();
  for (std::size_t i = 0; i < nums.size(); ++i) expected += (i ? "," : "") + sim::FormatDouble(nums[i]);
  expected += "\n";
  EXPECT_EQ(w.str(), expected);
}

TEST(Evaluation, AsWrittenIsWhatLoadEstimatesReadsBack) {
  EstimatorOutputs est;
  sim::Rng rng(11, sim::StreamId("as_written"), 0);
  for (int i = 0; i < 300; ++i) {
    const sim::TimeNs t = static_cast<sim::TimeNs>(i) * 50'000'001ll;
    est.dr.push_back({t,
                      sim::MakePose(rng.Normal(), rng.Normal(), 20 + rng.Normal(), 0.1 * rng.Normal(),
                                    0.1 * rng.Normal(), rng.Normal()),
                      sim::Vector6d::Zero()});
    est.slam.push_back(
        {t, sim::MakePose(rng.Normal(), 1e3 * rng.Normal(), rng.Normal(), 0, 0, rng.Normal()), sim::Vector6d::Zero()});
    if (i % 3 == 0) est.usbl.push_back(est.dr.back());
    est.dr_map.p_W.emplace_back(100 * rng.Normal(), 100 * rng.Normal(), 30 + rng.Normal());
    est.dr_map.submap_id.push_back(i / 40);
  }
  est.slam_map = est.dr_map;
  for (auto& p : est.slam_map.p_W) p.x() += 1.0 / 3.0;
  for (int k = 0; k < 4; ++k) {
    SubmapEstimate e;
    e.id = static_cast<std::uint64_t>(10 + k);
    e.t_center_ns = 1'000'000'007ll * k;
    for (int j = 0; j < 6; ++j) e.X_WI_dr[j] = rng.Normal(), e.X_WI_slam[j] = rng.Normal() / 3.0;
    e.P_slam = sim::Matrix6d::Identity() * 0.01;
    e.P_slam(0, 1) = e.P_slam(1, 0) = 1e-3 / 7.0;
    est.submap_estimates.push_back(e);
    // the evaluation floor's columns: ping ranges and the DR covariance
    est.submap_pings.push_back({static_cast<std::uint64_t>(100 * k), static_cast<std::uint64_t>(100 * k + 99)});
    est.submap_P_dr.push_back(sim::Matrix6d::Identity() * (0.5 + k / 3.0));
  }
  slam::RegistrationRecord r;
  r.dof = 2;
  r.U = Eigen::MatrixXd::Zero(2, 6);
  r.U(0, 0) = 1.0 / 3.0, r.U(1, 5) = -2.0 / 7.0;
  r.result.covariance = sim::Matrix6d::Identity() / 9.0;
  r.result.covariance(2, 4) = r.result.covariance(4, 2) = 1e-5 / 3.0;
  r.new_index = 3;
  r.ref_indices = {1, 2};
  r.accepted = true;
  r.outcome = slam::RegistrationOutcome::kGated;
  r.nis = NAN, r.gate = INFINITY, r.overlap_fraction = 1.0 / 3.0, r.result.iterations = 17;
  for (int j = 0; j < 6; ++j) r.q0.mean[j] = rng.Normal(), r.result.q[j] = rng.Normal() / 7.0;
  est.registrations.push_back(r);
  const auto dir = std::filesystem::temp_directory_path() / ("seatwin_as_written_" + std::to_string(::getpid()));
  sim::RunDirectory run(dir);
  std::vector<std::string> streams;
  WriteEstimates(run, est, &streams);
  const EstimatorOutputs read = LoadEstimates(run.partial_dir());
  const EstimatorOutputs mem = AsWritten(est);
  EXPECT_EQ(mem.dr, read.dr);
  EXPECT_EQ(mem.slam, read.slam);
  EXPECT_EQ(mem.usbl, read.usbl);
  EXPECT_EQ(mem.dr_map.p_W, read.dr_map.p_W);
  EXPECT_EQ(mem.slam_map.p_W, read.slam_map.p_W);
  EXPECT_EQ(mem.slam_map.submap_id, read.slam_map.submap_id);
  EXPECT_NE(mem.slam_map.p_W, est.slam_map.p_W);  // rounded to float32, as the file is
  ASSERT_EQ(mem.submap_estimates.size(), read.submap_estimates.size());
  for (std::size_t k = 0; k < read.submap_estimates.size(); ++k) {
    EXPECT_EQ(mem.submap_estimates[k].id, read.submap_estimates[k].id);
    EXPECT_EQ(mem.submap_estimates[k].t_center_ns, read.submap_estimates[k].t_center_ns);
    EXPECT_EQ(mem.submap_estimates[k].X_WI_dr, read.submap_estimates[k].X_WI_dr);
    EXPECT_EQ(mem.submap_estimates[k].X_WI_slam, read.submap_estimates[k].X_WI_slam);
    EXPECT_EQ(mem.submap_estimates[k].P_slam, read.submap_estimates[k].P_slam);
  }
  EXPECT_EQ(mem.submap_pings, est.submap_pings);
  EXPECT_EQ(read.submap_pings, est.submap_pings);
  EXPECT_EQ(read.submap_P_dr, est.submap_P_dr);
  EXPECT_EQ(mem.submap_P_dr, est.submap_P_dr);
  EXPECT_EQ(read.registrations[0].dof, 2);
  EXPECT_EQ(read.registrations[0].U, r.U);
  EXPECT_EQ(read.registrations[0].result.covariance, r.result.covariance);
  EXPECT_EQ(mem.registrations[0].U, r.U);
  ASSERT_EQ(mem.registrations.size(), 1u);
  EXPECT_EQ(mem.registrations[0].ref_indices, read.registrations[0].ref_indices);
  EXPECT_EQ(mem.registrations[0].q0.mean, read.registrations[0].q0.mean);
  EXPECT_EQ(mem.registrations[0].result.q, read.registrations[0].result.q);
  EXPECT_EQ(mem.registrations[0].accepted, read.registrations[0].accepted);
  // every column of the record reads back: the merged patch, the outcome, a NIS never reached (nan)
  EXPECT_EQ(read.registrations[0].ref_indices, r.ref_indices);
  EXPECT_EQ(read.registrations[0].outcome, r.outcome);
  EXPECT_TRUE(std::isnan(read.registrations[0].nis));
  EXPECT_EQ(read.registrations[0].gate, r.gate);
  EXPECT_EQ(read.registrations[0].overlap_fraction, r.overlap_fraction);
  EXPECT_EQ(read.registrations[0].result.iterations, 17);
  // without the maps, their names are still listed in the same place
  std::vector<std::string> names_only;
  WriteEstimates(run, est, &names_only, /*write_maps=*/false);
  EXPECT_EQ(names_only, streams);
  std::filesystem::remove_all(run.partial_dir());
}

// est/registrations.csv as written before the evaluation floor (no P_q / U columns), and a damaged one
std::filesystem::path RegistrationsRun(const std::string& name, const std::string& rows) {
  const auto dir = std::filesystem::temp_directory_path() / ("seatwin_reg_" + name + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "est");
  std::ofstream(dir / "est/registrations.csv")
      << "new_index,ref_index,merged,outcome,accepted,dof,nis,gate,overlap,iterations,q0_x_m,q0_y_m,q0_z_m,"
         "q0_roll_rad,q0_pitch_rad,q0_yaw_rad,q_x_m,q_y_m,q_z_m,q_roll_rad,q_pitch_rad,q_yaw_rad\n"
      << rows;
  return dir;
}

TEST(DatasetText, RegistrationsCsvWithoutTheFloorColumnsReadsBack) {
  const auto dir = RegistrationsRun("old", "4,2,3,not_converged,0,6,0,12.59,0.5,40,1,2,3,0.1,0.2,0.3,4,5,6,0,0,-0.5\n");
  EstimatorOutputs est;
  LoadSubmapRecords(dir, &est);
  ASSERT_EQ(est.registrations.size(), 1u);
  const slam::RegistrationRecord& r = est.registrations[0];
  EXPECT_EQ(r.new_index, 4u);
  EXPECT_EQ(r.ref_indices, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(r.outcome, slam::RegistrationOutcome::kNotConverged);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.gate, 12.59);
  EXPECT_EQ(r.result.iterations, 40);
  EXPECT_EQ(r.q0.mean[5], 0.3);
  EXPECT_EQ(r.result.q[5], -0.5);
  EXPECT_EQ(r.U.size(), 0);  // the old header has no U
  std::filesystem::remove_all(dir);
}

TEST(DatasetText, RegistrationsCsvRefusesADamagedRowAtItsLineAndColumn) {
  const std::string good = "4,2,1,gated,0,6,30,12.59,0.5,3,1,2,3,0.1,0.2,0.3,4,5,6,0,0,0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"4,2,1,lost,0,6,30,12.59,0.5,3,1,2,3,0.1,0.2,0.3,4,5,6,0,0,0\n", ":3:7: key 'outcome'"},  // unknown outcome
      {"4,-2,1,gated,0,6,30,12.59,0.5,3,1,2,3,0.1,0.2,0.3,4,5,6,0,0,0\n", ":3:3: key 'ref_index'"},
      {"4,2,1,gated,0,6,30,12.59,0.5,3,1,2,3,0.1,0.2,0.3,4,5,6,0,0,nan\n", ":3:"},  // a pose is finite
      {"4,2,1,gated,0,6,30,12.59\n", ":3:1: key 'CSV row'"},                        // cut short
      {"4,2,1.5,gated,0,6,30,12.59,0.5,3,1,2,3,0.1,0.2,0.3,4,5,6,0,0,0\n", ":3:5: key 'merged'"}};
  for (const auto& [row, where] : cases) {
    const auto dir = RegistrationsRun("bad", good + row);
    EstimatorOutputs est;
    try {
      LoadSubmapRecords(dir, &est);
      ADD_FAILURE() << "accepted: " << row;
    } catch (const sim::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("registrations.csv" + where), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
  }
}

TEST(Evaluation, MapToTruthOfTheTwoRadiusSearchIsTheFullSearch) {
  // points from 1 mm to 40 m off a rough Embree seabed: the tight-then-full closest-point search of
  // EvaluateEstimates gives every point the distance of one 50 m search, at 1 and 2 threads
  scenes::SeabedConfig bed;
  bed.extent_m = {40.0, 40.0};
  bed.resolution_m = 0.5;
  bed.tile_size_m = 20.0;
  bed.boulders = 3;
  bed.random_pockmarks = 2;
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(scenes::GenerateSeabed(bed, 3));
  EstimatorOutputs est;
  sim::Rng rng(2, sim::StreamId("m2t"), 0);
  for (int i = 0; i < 4000; ++i) {
    const double off = std::pow(10.0, -3.0 + 4.6 * rng.Uniform()) * (rng.Uniform() < 0.5 ? -1.0 : 1.0);
    est.dr_map.p_W.emplace_back(40 * rng.Uniform() - 20, 40 * rng.Uniform() - 20, bed.depth_m + off);
    est.dr_map.submap_id.push_back(i / 500);
  }
  est.slam_map = est.dr_map;
  std::vector<double> full;
  for (const auto& p : est.dr_map.p_W) {
    const render::ClosestPoint cp = scene->Closest(p, 50.0);
    full.push_back(cp.valid ? cp.distance_m : 50.0);
  }
  const eval::MapToTruth expected = eval::EvaluateMapToTruth(
      est.dr_map, [&, i = std::size_t{0}](const Eigen::Vector3d&) mutable { return full[i++]; });
  ASSERT_GT(expected.p95_m, 1.0);  // many points beyond the tight radius
  ASSERT_LT(expected.median_m, 10.0);
  for (int threads : {1, 2}) {
    const auto dir = std::filesystem::temp_directory_path() / ("seatwin_m2t_" + std::to_string(::getpid()));
    sim::RunDirectory run(dir);
    std::vector<std::string> streams;
    std::map<std::string, double> metrics;
    EvaluateEstimates(est, {}, scene.get(), true, run, &streams, &metrics, std::nullopt, threads);
    for (const std::string name : {"dr", "slam"}) {
      EXPECT_EQ(metrics[name + ".map_to_truth_mean_m"], expected.mean_m) << name << threads;
      EXPECT_EQ(metrics[name + ".map_to_truth_median_m"], expected.median_m);
      EXPECT_EQ(metrics[name + ".map_to_truth_p95_m"], expected.p95_m);
    }
    EXPECT_EQ(streams, (std::vector<std::string>{"est/dr_map.ply", "est/slam_map.ply"}));
    std::filesystem::remove_all(run.partial_dir());
  }
}

}  // namespace
}  // namespace seatwin::scenarios

namespace seatwin::scenarios {
namespace {

TEST(Evaluation, AsWrittenSlamFromAMovedMapRoundsEveryPointAsThePly) {
  // `seatwin run` scores AsWrittenSlam(std::move(outputs)) (the SLAM map rounded in place); `seatwin eval`
  // scores the PLY read back: every coordinate of every point, the last ones included, must be the PLY's
  // float32 (a vectorised in-place cast<float>().cast<double>() left the last points' x, y unrounded, so two
  // points' truth distances differed between run and eval)
  for (const std::size_t n : {1u, 2u, 3u, 5u, 1000u, 1001u}) {
    EstimatorOutputs est;
    sim::Rng rng(5, sim::StreamId("round"), n);
    for (std::size_t i = 0; i < n; ++i) {
      est.slam_map.p_W.emplace_back(36 + rng.Normal(), 9 + rng.Normal(), 10 + rng.Normal());
      est.slam_map.submap_id.push_back(static_cast<int>(i / 7));
    }
    std::vector<Eigen::Vector3d> expected;
    for (const auto& p : est.slam_map.p_W)
      expected.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    const EstimatorOutputs w = AsWrittenSlam(std::move(est));
    ASSERT_EQ(w.slam_map.p_W.size(), n);
    for (std::size_t i = 0; i < n; ++i)
      EXPECT_EQ(w.slam_map.p_W[i], expected[i]) << "point " << i << " of " << n << ": " << std::setprecision(17)
                                                << w.slam_map.p_W[i].transpose() << " vs " << expected[i].transpose();
  }
}

}  // namespace
}  // namespace seatwin::scenarios
