// `seatwin bench X …` and the studies forward to the sibling executables seatwin-bench / seatwin-study:
// the siblings are built next to seatwin, --help and every other argument pass through, the sibling's exit
// code is seatwin's, and a missing sibling is a clear exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

fs::path Sibling(const std::string& name) { return fs::path(SeatwinBinary()).parent_path() / name; }

TEST(BenchForwarding, TheBenchAndStudyExecutablesAreNextToSeatwin) {
  EXPECT_TRUE(fs::exists(Sibling("seatwin-bench"))) << Sibling("seatwin-bench");
  EXPECT_TRUE(fs::exists(Sibling("seatwin-study"))) << Sibling("seatwin-study");
}

TEST(BenchForwarding, HelpOfEveryBenchmarkComesFromSeatwinBench) {
  // the options of each benchmark, as only seatwin-bench knows them
  const std::pair<const char*, const char*> benches[] = {
      {"rays", "--workload"}, {"mbes", "--subrays"},         {"mbes-survey", "--rounds"}, {"laser", "--quick"},
      {"picp", "--quick"},    {"picp-real", "--from-truth"}, {"vehicle", "--duration-s"}};
  for (const auto& [name, option] : benches) {
    std::string out;
    EXPECT_EQ(RunSeatwin(std::string("bench ") + name + " --help", &out), 0) << name << "\n" << out;
    EXPECT_NE(out.find("Usage:"), std::string::npos) << name << "\n" << out;
    EXPECT_NE(out.find(option), std::string::npos) << name << "\n" << out;
  }
}

TEST(BenchForwarding, HelpOfEveryStudyComesFromSeatwinStudy) {
  const std::pair<const char*, const char*> studies[] = {
      {"cone-study", "--out"}, {"laser-scan", "--compensate"}, {"mbes sigma-study", "--altitude-m"}};
  for (const auto& [name, option] : studies) {
    std::string out;
    EXPECT_EQ(RunSeatwin(std::string(name) + " --help", &out), 0) << name << "\n" << out;
    EXPECT_NE(out.find("Usage:"), std::string::npos) << name << "\n" << out;
    EXPECT_NE(out.find(option), std::string::npos) << name << "\n" << out;
  }
}

TEST(BenchForwarding, ArgumentsAndExitCodesPassThrough) {
  std::string out;
  // an option seatwin-bench does not know: its parse error (exit 2), naming the option
  EXPECT_EQ(RunSeatwin("bench rays --no-such-option", &out), 2) << out;
  EXPECT_NE(out.find("--no-such-option"), std::string::npos) << out;
  // a positional argument reaches the benchmark: picp-real on a folder that is not a run is bad input
  const fs::path empty = FreshTempDir("bench_cli_not_a_run");
  EXPECT_EQ(RunSeatwin("bench picp-real " + empty.string(), &out), 2) << out;
  EXPECT_NE(out.find("seatwin-bench: error:"), std::string::npos) << out;
  // seatwin's own `bench` still lists the benchmarks and needs one
  EXPECT_EQ(RunSeatwin("bench --help", &out), 0) << out;
  EXPECT_NE(out.find("mbes-survey"), std::string::npos) << out;
  EXPECT_EQ(RunSeatwin("bench", &out), 2) << out;
}

TEST(BenchForwarding, AMissingSiblingIsExitTwoNamingIt) {
  // a copy of seatwin alone in a folder (a copy, not a link: /proc/self/exe would resolve a link)
  const fs::path dir = FreshTempDir("bench_cli_alone");
  const fs::path copy = dir / "seatwin";
  fs::copy_file(SeatwinBinary(), copy);
  fs::permissions(copy, fs::perms::owner_all);
  for (const char* args : {" bench rays --json", " cone-study --out x"}) {
    const std::string cmd = copy.string() + args + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
    const int status = pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status)) << out;
    EXPECT_EQ(WEXITSTATUS(status), 2) << args << "\n" << out;
    EXPECT_NE(out.find(std::string(args).find("bench") != std::string::npos ? "seatwin-bench" : "seatwin-study"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("missing"), std::string::npos) << out;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::test
