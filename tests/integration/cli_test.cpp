// The command-line contract: exit codes, located errors, nothing written on bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

TEST(Cli, VersionAndHelp) {
  std::string out;
  EXPECT_EQ(RunSeatwin("version", &out), 0);
  EXPECT_NE(out.find("seatwin 0."), std::string::npos) << out;
  for (const char* cmd : {"run", "validate", "version"}) {
    EXPECT_EQ(RunSeatwin(std::string(cmd) + " --help", &out), 0) << cmd;
    EXPECT_NE(out.find("Usage"), std::string::npos) << out;
  }
}

TEST(Cli, BadScenarioExitsTwoAndWritesNothing) {
  const fs::path dir = FreshTempDir("bad_scenario");
  std::ofstream(dir / "bad.yaml") << "schema_version: 1\nrandom_seed: 1\nduration_s: -5\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("run " + (dir / "bad.yaml").string() + " --out " + (dir / "run").string(), &out), 2);
  EXPECT_NE(out.find("bad.yaml:3:13: key 'duration_s': expected a value in [0, 1e+07], found '-5'"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "run"));
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  EXPECT_EQ(RunSeatwin("validate " + (dir / "bad.yaml").string(), &out), 2);
}

TEST(Cli, SyntaxErrorIsReportedAsSuch) {
  const fs::path dir = FreshTempDir("syntax");
  std::ofstream(dir / "s.yaml") << "schema_version: 1\nrandom_seed: [1\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + (dir / "s.yaml").string(), &out), 2);
  EXPECT_NE(out.find("syntax error"), std::string::npos) << out;
}

TEST(Cli, ValidateAcceptsTheDefault) {
  const fs::path dir = FreshTempDir("validate");
  std::string yaml;
  ASSERT_EQ(RunSeatwin("default-scenario", &yaml), 0);
  std::ofstream(dir / "d.yaml") << yaml;
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + (dir / "d.yaml").string(), &out), 0) << out;
}

TEST(Cli, ImpossibleExpectationExitsOneWithJUnitFailure) {
  const fs::path dir = FreshTempDir("expect");
  std::ofstream(dir / "e.yaml") << "schema_version: 1\nrandom_seed: 1\nduration_s: 1\n"
                                   "expect: [{metric: truth.samples, below: 0}]\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("run " + (dir / "e.yaml").string() + " --quiet --out " + (dir / "run").string() + " --junit " +
                           (dir / "junit.xml").string(),
                       &out),
            1)
      << out;
  std::ifstream in(dir / "junit.xml");
  const std::string xml((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(xml.find("failures=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<failure"), std::string::npos) << xml;
  EXPECT_TRUE(fs::exists(dir / "run/manifest.json"));  // the run itself completed
}

TEST(Cli, UnknownOptionIsBadInput) {
  std::string out;
  EXPECT_EQ(RunSeatwin("run --out /tmp/x --frobnicate", &out), 2);
}

}  // namespace
}  // namespace seatwin::test

namespace seatwin::test {
namespace {

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(Cli, SlamReadsOnlyMeasurementsAndEvalReproducesMetrics) {
  const fs::path dir = FreshTempDir("slam_offline");
  std::string out;
  ASSERT_EQ(RunSeatwin("run --quiet --out " + (dir / "run").string(), &out), 0) << out;
  // a copy without truth/: the offline SLAM must give the same trajectory
  fs::copy(dir / "run", dir / "copy", fs::copy_options::recursive);
  fs::remove_all(dir / "copy/truth");
  ASSERT_EQ(RunSeatwin("slam " + (dir / "copy").string() + " --out " + (dir / "slam").string(), &out), 0) << out;
  EXPECT_EQ(Slurp(dir / "slam/est/slam.tum"), Slurp(dir / "run/est/slam.tum"));
  EXPECT_EQ(Slurp(dir / "slam/est/dr.tum"), Slurp(dir / "run/est/dr.tum"));
  EXPECT_FALSE(Slurp(dir / "run/est/slam.tum").empty());
  for (const char* f : {"est/submaps.csv", "est/registrations.csv"})
    EXPECT_EQ(Slurp(dir / "slam" / f), Slurp(dir / "run" / f)) << f;
  // the estimators online on their own thread (--threads 2) write the same bytes as inline (--threads 1)
  ASSERT_EQ(RunSeatwin("run --quiet --threads 2 --out " + (dir / "run2").string(), &out), 0) << out;
  for (const char* f : {"est/dr.tum", "est/slam.tum", "est/submaps.csv", "est/registrations.csv", "est/dr_map.ply",
                        "est/slam_map.ply", "metrics.json"})
    EXPECT_EQ(Slurp(dir / "run2" / f), Slurp(dir / "run" / f)) << f;
  // re-scoring from the files gives the metrics the run computed
  const std::string before = Slurp(dir / "run/metrics.json");
  ASSERT_EQ(RunSeatwin("eval " + (dir / "run").string(), &out), 0) << out;
  EXPECT_EQ(Slurp(dir / "run/metrics.json"), before);
  EXPECT_NE(out.find("ate_rmse_m"), std::string::npos) << out;
  // a dataset that is not a complete run is refused as bad input
  fs::remove(dir / "copy/manifest.json");
  EXPECT_EQ(RunSeatwin("slam " + (dir / "copy").string() + " --out " + (dir / "slam2").string(), &out), 2) << out;
}

}  // namespace
}  // namespace seatwin::test
