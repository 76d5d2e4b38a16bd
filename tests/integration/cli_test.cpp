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
  EXPECT_NE(out.find("bad.yaml:3:13: key 'duration_s': expected a value in [0, 1e+07], found '-5'"),
            std::string::npos)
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
  EXPECT_EQ(RunSeatwin("run " + (dir / "e.yaml").string() + " --quiet --out " + (dir / "run").string() +
                           " --junit " + (dir / "junit.xml").string(),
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
