// `seatwin sweep run`: resumable (complete shards skipped, a shard killed mid-run rerun), failed shards retried
// once and listed (sweeps/local_runner.h). Drives the seatwin executable on tests/sweeps/tiny.yaml.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sim/dataset.h"
#include "sweeps/plan.h"
#include "test_utils/cli.h"

namespace seatwin::sweeps {
namespace {

namespace fs = std::filesystem;

fs::path PlanTiny(const std::string& name, int seeds, const std::string& plan_flags = "") {
  const fs::path dir = test::FreshTempDir(name);
  sim::WriteFile(dir / "sweep.yaml", "base: " + (test::SourceDir() / "tests/sweeps/tiny.yaml").string() +
                                         "\nseeds: {from: 1, count: " + std::to_string(seeds) + "}\n");
  std::string out;
  EXPECT_EQ(test::RunSeatwin(
                "sweep plan " + (dir / "sweep.yaml").string() + " --out " + (dir / "plan").string() + plan_flags, &out),
            0)
      << out;
  return dir / "plan";
}

// `seatwin run` of shard i, killed with SIGKILL once its partial run directory exists
void RunAndKillMidway(const Plan& plan, int i) {
  const std::vector<std::string> args = ShardRunArguments(plan, i);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<std::string> words = {test::SeatwinBinary()};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const fs::path partial = plan.RunPath(i).string() + ".partial";
  for (int k = 0; k < 600 && !fs::exists(partial / "manifest.json"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
}

TEST(SweepRun, ResumeSkipsCompletedShardsAndRerunsAKilledOne) {
  const fs::path dir = PlanTiny("sweep_resume", 3);
  const Plan plan = ReadPlan(dir);
  std::string out;
  ASSERT_EQ(test::RunSeatwin("sweep shard " + dir.string() + " 0", &out), 0) << out;
  ASSERT_TRUE(ShardComplete(plan, 0));
  const std::string manifest0 = sim::ReadFile(plan.RunPath(0) / "manifest.json");
  RunAndKillMidway(plan, 1);
  // a killed shard leaves no complete manifest: only its marked partial folder
  EXPECT_FALSE(ShardComplete(plan, 1));
  EXPECT_FALSE(fs::exists(plan.RunPath(1)));
  EXPECT_TRUE(fs::exists(plan.RunPath(1).string() + ".partial"));

  ASSERT_EQ(test::RunSeatwin("sweep run " + dir.string() + " --jobs 2", &out), 0) << out;
  EXPECT_NE(out.find("1 of 3 shards already complete, 2 to run"), std::string::npos) << out;
  EXPECT_NE(out.find("1 skipped (complete), 2 completed"), std::string::npos) << out;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(ShardComplete(plan, i)) << i;
  EXPECT_FALSE(fs::exists(plan.RunPath(1).string() + ".partial"));
  EXPECT_EQ(sim::ReadFile(plan.RunPath(0) / "manifest.json"), manifest0);  // shard 0 was not run again

  ASSERT_EQ(test::RunSeatwin("sweep run " + dir.string() + " --jobs 2", &out), 0) << out;
  EXPECT_NE(out.find("3 of 3 shards already complete, 0 to run"), std::string::npos) << out;

  // collected: the three seeds' statistics, the plots and the page
  ASSERT_EQ(test::RunSeatwin("sweep collect " + dir.string(), &out), 0) << out;
  EXPECT_NE(sim::ReadFile(dir / "sweep.csv").find("\n,,dr.ate_rmse_m,3,"), std::string::npos);
  EXPECT_NE(sim::ReadFile(dir / "report/index.html").find("3 of 3 shards"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(dir / "report/dr_vs_slam.png"));
}

TEST(SweepRun, FailedShardsAreRetriedOnceAndListed) {
  const fs::path dir = PlanTiny("sweep_failing", 2, " --no-report");
  const Plan plan = ReadPlan(dir);
  for (int i = 0; i < 2; ++i) sim::WriteFile(plan.ScenarioPath(i), "schema_version: 1\nrandom_seed: 1\nspeed: 3\n");
  std::string out;
  EXPECT_EQ(test::RunSeatwin("sweep run " + dir.string() + " --jobs 2", &out), 1) << out;
  EXPECT_NE(out.find("0 completed, 0 completed with a failed expectation, 2 failed"), std::string::npos) << out;
  EXPECT_NE(out.find("failed: shard-0000 (exit 2;"), std::string::npos) << out;
  EXPECT_NE(out.find("failed: shard-0001 (exit 2;"), std::string::npos) << out;
  // two attempts each, both in the shard's log
  const std::string log = sim::ReadFile(plan.LogPath(1));
  const std::size_t first = log.find("unknown key 'speed'");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_NE(log.find("unknown key 'speed'", first + 1), std::string::npos) << log;
  EXPECT_EQ(test::RunSeatwin("sweep shard " + dir.string() + " 1", &out), 1) << out;
  EXPECT_NE(out.find("shard-0001 FAILED (exit 2)"), std::string::npos) << out;
}

// `sweep plan --no-report`: every shard runs `seatwin run --no-report` (no report/ and the manifest lists
// none), the metrics are the same as with the report, and the sweep's own report is still drawn
TEST(SweepRun, NoReportPlansShardsWithoutTheirRunReports) {
  const fs::path with = PlanTiny("sweep_with_report", 1), without = PlanTiny("sweep_no_report", 1, " --no-report");
  EXPECT_TRUE(ReadPlan(with).shard_reports);
  ASSERT_FALSE(ReadPlan(without).shard_reports);
  const std::vector<std::string> args = ShardRunArguments(ReadPlan(without), 0);
  EXPECT_EQ(args.back(), "--no-report");
  std::string out;
  for (const fs::path& dir : {with, without}) ASSERT_EQ(test::RunSeatwin("sweep run " + dir.string(), &out), 0) << out;
  EXPECT_TRUE(fs::is_regular_file(ReadPlan(with).RunPath(0) / "report/index.html"));
  EXPECT_FALSE(fs::exists(ReadPlan(without).RunPath(0) / "report"));
  EXPECT_EQ(sim::ReadFile(ReadPlan(without).RunPath(0) / "manifest.json").find("report/"), std::string::npos);
  EXPECT_EQ(sim::ReadFile(ReadPlan(with).RunPath(0) / "metrics.json"),
            sim::ReadFile(ReadPlan(without).RunPath(0) / "metrics.json"));
  ASSERT_EQ(test::RunSeatwin("sweep collect " + without.string(), &out), 0) << out;
  EXPECT_TRUE(fs::is_regular_file(without / "report/index.html"));
}

TEST(SweepRun, PlanRefusesANonEmptyFolderAndRunRefusesAFolderWithoutPlan) {
  const fs::path dir = PlanTiny("sweep_refuse", 1);
  std::string out;
  EXPECT_EQ(
      test::RunSeatwin("sweep plan " + (dir.parent_path() / "sweep.yaml").string() + " --out " + dir.string(), &out), 2)
      << out;
  EXPECT_EQ(test::RunSeatwin("sweep run " + (dir / "scenarios").string(), &out), 2) << out;
  EXPECT_NE(out.find("no plan.json"), std::string::npos) << out;
}

}  // namespace
}  // namespace seatwin::sweeps
