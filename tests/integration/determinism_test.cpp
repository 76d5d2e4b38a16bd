// Same scenario and seed → byte-identical run directories, at 1 and 2 threads (manifest timestamp aside).
#include <gtest/gtest.h>

#include <filesystem>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

// every short scenario runs through this check ("" = the embedded default)
class Determinism : public ::testing::TestWithParam<std::string> {};

TEST_P(Determinism, SameSeedSameBytesAtAnyThreadCount) {
  const std::string scenario = GetParam().empty() ? "" : (SourceDir() / GetParam()).string();
  const std::string tag = GetParam().empty() ? "default" : fs::path(GetParam()).stem().string();
  const fs::path dir = FreshTempDir("determinism_" + tag);
  std::string out;
  ASSERT_EQ(RunSeatwin("run " + scenario + " --quiet --threads 1 --out " + (dir / "a").string(), &out), 0) << out;
  ASSERT_EQ(RunSeatwin("run " + scenario + " --quiet --threads 2 --out " + (dir / "b").string(), &out), 0) << out;
  EXPECT_EQ(DiffRunDirs(dir / "a", dir / "b"), std::vector<std::string>{});
  // a different seed must change something (the check can fail); its expectations may pass or fail (exit 1)
  const int rc = RunSeatwin("run " + scenario + " --quiet --seed 987654 --out " + (dir / "d").string(), &out);
  ASSERT_TRUE(rc == 0 || rc == 1) << out;
  EXPECT_FALSE(DiffRunDirs(dir / "a", dir / "d").empty());
}

INSTANTIATE_TEST_SUITE_P(ShortScenarios, Determinism,
                         ::testing::Values(std::string(""),
                                           std::string("scenarios/reference/pockmarks_survey_short.yaml"),
                                           std::string("scenarios/reference/harbour_pantilt_short.yaml"),
                                           std::string("scenarios/reference/rock_orbits_short.yaml"),
                                           std::string("scenarios/reference/cliff_survey_short.yaml"),
                                           std::string("scenarios/reference/lava_tongue_rollbias_short.yaml"),
                                           std::string("scenarios/reference/lava_tongue_control_short.yaml"),
                                           std::string("scenarios/reference/all_sensors_short.yaml")));

}  // namespace
}  // namespace seatwin::test
