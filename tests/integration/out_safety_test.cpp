// `--out` never deletes what seatwin did not create (sim/run_directory.h), end to end with the executable;
// and the command-line items of issue 15 (unknown command, --quiet failures, the report child after kill -9).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTinyScenario = "schema_version: 1\nrandom_seed: 1\nduration_s: 1\n";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// a folder with the tiny scenario in it; returns its path
fs::path TinySetup(const std::string& name) {
  const fs::path dir = FreshTempDir("out_" + name);
  std::ofstream(dir / "tiny.yaml") << kTinyScenario;
  return dir;
}

std::string RunTiny(const fs::path& dir, const std::string& out_and_flags) {
  return "run " + (dir / "tiny.yaml").string() + " --quiet --out " + out_and_flags;
}

TEST(OutSafety, FolderWithAUserFileIsRefusedAndTheFileSurvives) {
  const fs::path dir = TinySetup("user_folder");
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine/thesis.tex") << "precious\n";
  std::string out;
  for (const char* flags : {"", " --overwrite"}) {
    EXPECT_EQ(RunSeatwin(RunTiny(dir, (dir / "mine").string() + flags), &out), 2) << out;
    EXPECT_NE(out.find("seatwin: error: "), std::string::npos) << out;
    EXPECT_EQ(Slurp(dir / "mine/thesis.tex"), "precious\n");
    EXPECT_FALSE(fs::exists(dir / "mine.partial"));
  }
  // a regular file is refused too (it was deleted, exit 0)
  EXPECT_EQ(RunSeatwin(RunTiny(dir, (dir / "mine/thesis.tex").string()), &out), 2) << out;
  EXPECT_EQ(Slurp(dir / "mine/thesis.tex"), "precious\n");
  // '.' in a folder with files
  EXPECT_EQ(RunSeatwinIn(dir / "mine", RunTiny(dir, "."), &out), 2) << out;
  EXPECT_EQ(RunSeatwinIn(dir / "mine", RunTiny(dir, "./"), &out), 2) << out;
  EXPECT_EQ(Slurp(dir / "mine/thesis.tex"), "precious\n");
  EXPECT_TRUE(fs::exists(dir / "tiny.yaml"));
  fs::remove_all(dir);
}

TEST(OutSafety, TrailingSlashCommitsTheRunAndOverwriteReruns) {
  const fs::path dir = TinySetup("slash");
  std::string out;
  ASSERT_EQ(RunSeatwin(RunTiny(dir, (dir / "run").string() + "/"), &out), 0) << out;
  EXPECT_NE(Slurp(dir / "run/manifest.json").find("\"complete\": true"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  // a rerun into it is refused without --overwrite (the run intact), and replaces it with
  const std::string manifest = Slurp(dir / "run/manifest.json");
  EXPECT_EQ(RunSeatwin(RunTiny(dir, (dir / "run").string()), &out), 2) << out;
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_EQ(Slurp(dir / "run/manifest.json"), manifest);
  std::ofstream(dir / "run/stale.txt") << "from before\n";
  EXPECT_EQ(RunSeatwin(RunTiny(dir, (dir / "run").string() + " --overwrite"), &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir / "run/manifest.json"));
  EXPECT_FALSE(fs::exists(dir / "run/stale.txt"));  // a fresh run, not a merge
  EXPECT_FALSE(fs::exists(dir / "run.old"));
  // the scenario's own folder (it holds the input) is refused even with --overwrite
  EXPECT_EQ(RunSeatwin(RunTiny(dir, dir.string() + " --overwrite"), &out), 2) << out;
  EXPECT_NE(out.find("holds the input"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(OutSafety, SlamOntoItsDatasetIsRefusedWithTheDatasetIntact) {
  const fs::path dir = TinySetup("slam_onto_input");
  std::string out;
  ASSERT_EQ(RunSeatwin(RunTiny(dir, (dir / "run").string()), &out), 0) << out;
  fs::copy(dir / "run", dir / "copy", fs::copy_options::recursive);
  const std::string run = (dir / "run").string();
  // (the other spellings of the same folders: tests/sim/run_directory_test.cpp)
  for (const std::string& target : {run, run + "/", run + "/ --overwrite", run + "/est --overwrite"}) {
    EXPECT_EQ(RunSeatwin("slam " + run + " --out " + target, &out), 2) << target << "\n" << out;
    EXPECT_NE(out.find("input"), std::string::npos) << out;
  }
  EXPECT_EQ(DiffRunDirs(dir / "run", dir / "copy"), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  fs::remove_all(dir);
}

TEST(OutSafety, StaleForeignPartialIsRefused) {
  const fs::path dir = TinySetup("foreign_partial");
  fs::create_directories(dir / "run.partial");
  std::ofstream(dir / "run.partial/notes.txt") << "mine\n";
  std::string out;
  EXPECT_EQ(RunSeatwin(RunTiny(dir, (dir / "run").string()), &out), 2) << out;
  EXPECT_NE(out.find("not made by seatwin"), std::string::npos) << out;
  EXPECT_EQ(Slurp(dir / "run.partial/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(dir / "run"));
  fs::remove_all(dir);
}

TEST(OutSafety, ErrorWhileBuildingTheWorldLeavesNothingBehind) {
  const fs::path dir = TinySetup("world_error");
  // valid to the loader, refused when the world is built (a glTF that is not one)
  std::ofstream(dir / "fake.glb") << "not a glTF file\n";
  std::ofstream(dir / "w.yaml") << kTinyScenario
                                << "world:\n  objects:\n    - name: wreck\n      gltf: fake.glb\n"
                                   "      X_WO: {translation_m: [0, 0, 30], rpy_deg: [0, 0, 0]}\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("run " + (dir / "w.yaml").string() + " --quiet --out " + (dir / "run").string(), &out), 2)
      << out;
  EXPECT_FALSE(fs::exists(dir / "run"));
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  fs::remove_all(dir);
}

TEST(OutSafety, UnknownCommandIsNamedWithTheValidOnes) {
  std::string out;
  EXPECT_EQ(RunSeatwin("bogus", &out), 2) << out;
  EXPECT_NE(out.find("unknown command 'seatwin bogus'"), std::string::npos) << out;
  for (const char* cmd : {"run", "validate", "slam", "eval", "scene", "version"})
    EXPECT_NE(out.find(cmd), std::string::npos) << cmd << "\n" << out;
  EXPECT_EQ(RunSeatwin("bench nonsense", &out), 2) << out;
  EXPECT_NE(out.find("unknown command 'seatwin bench nonsense'"), std::string::npos) << out;
  // the rule is in the help
  EXPECT_EQ(RunSeatwin("run --help", &out), 0) << out;
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_NE(out.find("never deletes what it did not create"), std::string::npos) << out;
}

TEST(OutSafety, QuietNamesTheFailedExpectation) {
  const fs::path dir = FreshTempDir("out_quiet");
  std::ofstream(dir / "e.yaml") << kTinyScenario
                                << "expect: [{metric: truth.samples, below: 0}, {metric: truth.samples, above: 0}]\n";
  std::string out;
  EXPECT_EQ(RunSeatwin("run " + (dir / "e.yaml").string() + " --quiet --out " + (dir / "run").string(), &out), 1)
      << out;
  EXPECT_NE(out.find("FAILED: truth.samples = "), std::string::npos) << out;
  EXPECT_NE(out.find(" < 0"), std::string::npos) << out;
  EXPECT_EQ(out.find(" > 0"), std::string::npos) << out;  // only the failed one
  fs::remove_all(dir);
}

// ---- the report's child after kill -9

// the pids whose command line starts with `argv0` and contains `needle`
std::vector<pid_t> ProcessesWith(const std::string& argv0, const std::string& needle) {
  std::vector<pid_t> pids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmdline = Slurp(e.path() / "cmdline");
    if (cmdline.rfind(argv0 + '\0', 0) == 0 && cmdline.find(needle) != std::string::npos)
      pids.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return pids;
}

// running (not gone, not a zombie)
bool Alive(pid_t pid) {
  const std::string stat = Slurp("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z' && stat[paren + 2] != 'X';
}

TEST(OutSafety, ReportChildDiesWithSeatwin) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3: no report child";
  const fs::path dir = TinySetup("kill9");
  const std::string run = (dir / "run").string();
  const std::string bin = SeatwinBinary(), scenario = (dir / "tiny.yaml").string();
  const pid_t seatwin = ::fork();
  ASSERT_GE(seatwin, 0);
  if (seatwin == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl(bin.c_str(), bin.c_str(), "run", scenario.c_str(), "--quiet", "--out", run.c_str(), nullptr);
    ::_exit(127);
  }
  // wait for the report stage: the python child working on the partial run, then stop it there (so it
  // cannot finish on its own) and kill seatwin
  const std::string partial = run + ".partial";
  std::vector<pid_t> python;
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 60 * 200 && python.empty() && !exited; ++i) {
    python = ProcessesWith("/usr/bin/python3", partial);
    exited = python.empty() && ::waitpid(seatwin, &status, WNOHANG) == seatwin;
    if (python.empty() && !exited) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(exited) << "seatwin finished before its report child was seen";
  ASSERT_EQ(python.size(), 1u);
  ::kill(python[0], SIGSTOP);
  ::kill(seatwin, SIGKILL);
  ASSERT_EQ(::waitpid(seatwin, &status, 0), seatwin);
  bool alive = true;
  for (int i = 0; i < 200 && alive; ++i) {
    alive = Alive(python[0]);
    if (alive) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(alive) << "the report's python (pid " << python[0] << ") outlived seatwin";
  if (alive) ::kill(python[0], SIGKILL);  // (the process this test started)
  // the kill left a marked partial: the next run removes it and commits
  EXPECT_TRUE(fs::exists(partial));
  std::string out;
  EXPECT_EQ(RunSeatwin("run " + scenario + " --quiet --out " + run, &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir / "run/manifest.json"));
  EXPECT_FALSE(fs::exists(partial));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::test
