// Faults (issue 25, docs/reliability.md), end to end with the seatwin executable: kill -9 at seeded points
// of a run, a full disk (RLIMIT_FSIZE with SIGXFSZ ignored: every write past the limit fails with EFBIG, as
// on a full file system), ENOSPC injected into each file every command writes (SEATWIN_FAULT_INJECT,
// sim/byte_sink.h: after N bytes, on a flush, on close), a read-only or unusable output parent. The invariant
// everywhere: a directory at a run's path is either absent or the complete run, byte for byte (DiffRunDirs against a
// reference run of the same scenario, deterministic), and no other run is ever touched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "sim/rng.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

fs::path Scenario() { return SourceDir() / "tests/fuzz/fault_run.yaml"; }

struct ChildOptions {
  long file_size_limit_bytes = -1;  ///< RLIMIT_FSIZE (with SIGXFSZ ignored), -1 = none
  bool drop_root = false;           ///< run as nobody (so file permissions bind)
  std::string fault;                ///< SEATWIN_FAULT_INJECT (sim/byte_sink.h), "" = none
  bool no_report = false;           ///< --no-report (the Python report is most of a short run's time)
};

// starts `seatwin run <scenario> --quiet --threads 2 --out <out> [extra]`, output to `log` (a file), or to
// the pipe `log_fd` when >= 0 (a file size limit binds the log file too); returns the pid
pid_t StartRun(const fs::path& out, const fs::path& log, const ChildOptions& o = {}, const char* extra = nullptr,
               int log_fd = -1) {
  const std::string exe = SeatwinBinary(), scenario = Scenario().string(), out_s = out.string();
  std::vector<const char*> argv = {exe.c_str(), "run", scenario.c_str(), "--quiet",
                                   "--threads", "2",   "--out",          out_s.c_str()};
  if (extra != nullptr) argv.push_back(extra);
  if (o.no_report) argv.push_back("--no-report");
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = log_fd >= 0 ? log_fd : ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    ::dup2(fd, 1), ::dup2(fd, 2);
    if (o.file_size_limit_bytes >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit lim{static_cast<rlim_t>(o.file_size_limit_bytes), static_cast<rlim_t>(o.file_size_limit_bytes)};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    if (!o.fault.empty()) ::setenv("SEATWIN_FAULT_INJECT", o.fault.c_str(), 1);
    if (o.drop_root && ::getuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(126);
    ::execv(exe.c_str(), const_cast<char* const*>(argv.data()));
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// runs to the end with the output captured through a pipe; returns the exit code
int RunCaptured(const fs::path& out, const ChildOptions& o, std::string* log, const char* extra = nullptr) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = StartRun(out, "", o, extra, fds[1]);
  ::close(fds[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) log->append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  return Wait(pid);
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// the one reference run every other is compared with (made once per test process, in a folder of the test's
// own: CTest runs each test in its own process, two at once with -j2)
const fs::path& Reference() {
  static const fs::path ref = [] {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const fs::path d = FreshTempDir("fault_reference_" + test) / "run";
    const fs::path log = d.parent_path() / "log.txt";
    EXPECT_EQ(Wait(StartRun(d, log)), 0) << Slurp(log);
    return d;
  }();
  return ref;
}

// a path holds nothing, or the complete run, identical to the reference
void ExpectAbsentOrComplete(const fs::path& run, const std::string& context) {
  if (!fs::exists(run)) return;
  EXPECT_EQ(DiffRunDirs(Reference(), run), std::vector<std::string>{}) << context << ": " << run;
}

TEST(Faults, KillNineAtTwentySeededPointsNeverLeavesAnIncompleteRunOrTouchesAnother) {
  const fs::path root = FreshTempDir("fault_kill");
  // a finished run at another path, and one being replaced (--overwrite) by the killed reruns
  const fs::path other = root / "other", replaced = root / "replaced";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(Wait(StartRun(other, root / "other.log")), 0) << Slurp(root / "other.log");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(Wait(StartRun(replaced, root / "replaced.log")), 0);
  ASSERT_TRUE(DiffRunDirs(Reference(), other).empty());
  int finished = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    // the kill point: uniform over 1.1 × one run's wall time (a few runs finish first), seed 25
    sim::Rng rng(25, sim::StreamId("fault_test.kill"), k);
    const double at_s = rng.Uniform(0.0, 1.1 * run_s);
    const bool overwrite = k % 2 == 1;  // odd points replace a complete run, even ones write a fresh path
    const fs::path target = overwrite ? replaced : root / ("fresh_" + std::to_string(k));
    const pid_t pid = StartRun(target, root / "kill.log", {}, overwrite ? "--overwrite" : nullptr);
    std::this_thread::sleep_for(std::chrono::duration<double>(at_s));
    ::kill(pid, SIGKILL);  // (the child this test started)
    const int rc = Wait(pid);
    finished += rc == 0;
    const std::string context = "kill point " + std::to_string(k) + " at " + std::to_string(at_s) + " s";
    ExpectAbsentOrComplete(target, context);
    if (overwrite) {
      EXPECT_TRUE(fs::exists(replaced)) << context << ": the replaced run is gone";
    }
    EXPECT_TRUE(DiffRunDirs(Reference(), other).empty()) << context << ": the other run changed";
  }
  // the partial folders a kill leaves are marked as seatwin's: the next run at each path takes it over
  ASSERT_EQ(Wait(StartRun(root / "fresh_0", root / "again.log")), 0) << Slurp(root / "again.log");
  ExpectAbsentOrComplete(root / "fresh_0", "rerun after the kill");
  EXPECT_FALSE(fs::exists(root / "fresh_0.partial"));
  EXPECT_LT(finished, 20) << "no kill point fell inside a run";
}

TEST(Faults, FullDiskFailsWithAClearErrorAndLeavesNoCompleteLookingRun) {
  const fs::path root = FreshTempDir("fault_disk");
  std::uintmax_t largest = 0;
  for (const auto& e : fs::recursive_directory_iterator(Reference()))
    if (e.is_regular_file()) largest = std::max(largest, e.file_size());
  // limits from 1 byte to twice the largest file, seeded; below the largest file the run must fail
  for (std::uint64_t k = 0; k < 6; ++k) {
    sim::Rng rng(25, sim::StreamId("fault_test.disk"), k);
    const long limit = k == 0 ? 1 : static_cast<long>(rng.Uniform(1.0, 2.0 * static_cast<double>(largest)));
    const fs::path out = root / ("run_" + std::to_string(k));
    ChildOptions o;
    o.file_size_limit_bytes = limit;
    std::string log;
    const int rc = RunCaptured(out, o, &log);
    const std::string context = "file size limit " + std::to_string(limit) + " B (largest file " +
                                std::to_string(largest) + " B): " + log;
    if (static_cast<std::uintmax_t>(limit) < largest) {
      EXPECT_EQ(rc, 2) << context;
      EXPECT_NE(log.find("File too large"), std::string::npos) << context;
      EXPECT_FALSE(fs::exists(out)) << context;
      EXPECT_FALSE(fs::exists(out.string() + ".partial")) << context;
    } else {
      EXPECT_EQ(rc, 0) << context;
      ExpectAbsentOrComplete(out, context);
    }
  }
}

// the files under `dir` (relative, sorted) with their sizes
std::vector<std::pair<std::string, std::uintmax_t>> FilesOf(const fs::path& dir) {
  std::vector<std::pair<std::string, std::uintmax_t>> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.emplace_back(fs::relative(e.path(), dir).generic_string(), e.file_size());
  std::sort(files.begin(), files.end());
  return files;
}

// the k-th of the three injected faults for a file of `size` bytes: ENOSPC after half its bytes, on its first
// flush (for a small file: at Close, before any byte), or on close after every byte (an empty file: on close)
std::string KthFault(std::size_t k, std::uintmax_t size) {
  if (size == 0 || k % 3 == 2) return "close";
  return k % 3 == 0 ? "after=" + std::to_string(size / 2) : "flush=1";
}

// what a command failed by an injected fault in `rel` must say: exit 2, the file and ENOSPC named
void ExpectClearWriteError(int rc, const std::string& log, const std::string& rel, const std::string& context) {
  EXPECT_EQ(rc, 2) << context << log;
  EXPECT_NE(log.find(rel + ": write failed"), std::string::npos) << context << log;
  EXPECT_NE(log.find("No space left on device"), std::string::npos) << context << log;
}

// the environment variable for the commands this process runs through a shell (RunSeatwin)
struct ScopedFault {
  explicit ScopedFault(const std::string& spec) { ::setenv("SEATWIN_FAULT_INJECT", spec.c_str(), 1); }
  ~ScopedFault() { ::unsetenv("SEATWIN_FAULT_INJECT"); }
};

// Every file a run writes through sim::FileSink (all but report/, which the Python script draws: a failed
// report is a warning by design, docs/reliability.md), each failed once by ENOSPC (the faults rotating): the
// run exits 2 naming the file, and leaves nothing (a fresh path) or the previous complete run byte for byte
// (--overwrite); never a partial folder, never a manifest that says complete. The runs skip the report (most
// of their time; it comes after every other file) but one: manifest.json is written twice, provisional
// (complete: false) before the report and complete after it, listing report/ too; `after=<its size - 1>` with
// the report passes the shorter provisional one and fails the final one, the last write before the commit.
TEST(Faults, EnospcInEveryFileOfARunFailsItClearlyAndLeavesNoCompleteLookingRun) {
  const fs::path root = FreshTempDir("fault_inject");
  const fs::path replaced = root / "replaced";
  ASSERT_EQ(Wait(StartRun(replaced, root / "replaced.log")), 0) << Slurp(root / "replaced.log");
  struct Case {
    std::string file, fault;
    bool no_report = true;
  };
  std::vector<Case> cases;
  for (const auto& [rel, size] : FilesOf(Reference())) {
    if (rel.rfind("report/", 0) == 0) continue;
    cases.push_back({rel, KthFault(cases.size(), size)});
    if (rel == "manifest.json") cases.push_back({rel, "after=" + std::to_string(size - 1), false});
  }
  ASSERT_GE(cases.size(), 25u);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const bool overwrite = k % 2 == 1;
    const fs::path target = overwrite ? replaced : root / ("fresh_" + std::to_string(k));
    ChildOptions o;
    o.fault = cases[k].file + ":" + cases[k].fault;
    o.no_report = cases[k].no_report;
    std::string log;
    const int rc = RunCaptured(target, o, &log, overwrite ? "--overwrite" : nullptr);
    const std::string context = o.fault + (overwrite ? " (--overwrite of a complete run): " : ": ");
    ExpectClearWriteError(rc, log, cases[k].file, context);
    EXPECT_FALSE(fs::exists(target.string() + ".partial")) << context;
    if (overwrite) {
      EXPECT_EQ(DiffRunDirs(Reference(), replaced), std::vector<std::string>{}) << context;
    } else {
      EXPECT_FALSE(fs::exists(target)) << context;
    }
  }
}

// The other writers: the bag of `run --mcap`, `export mcap` (the bag and its topic map beside it),
// `import mcap` and `slam` (each file of the dataset or run they write): exit 2 naming the file, and no
// output that passes as complete (no bag, no dataset or run folder, no partial folder).
TEST(Faults, EnospcInTheBagsAndInEveryFileOfImportAndSlamIsAClearError) {
  const fs::path root = FreshTempDir("fault_inject_other");
  const std::string ref = Reference().string();
  for (const std::string fault : {"run.mcap:after=5000", "run.topics.yaml:close"}) {
    ChildOptions o;
    o.fault = fault;
    o.no_report = true;
    std::string log;
    const fs::path out = root / "with_bag";
    ExpectClearWriteError(RunCaptured(out, o, &log, "--mcap"), log, fault.substr(0, fault.find(':')), fault + ": ");
    EXPECT_FALSE(fs::exists(out)) << fault;
    EXPECT_FALSE(fs::exists(out.string() + ".partial")) << fault;
  }
  const fs::path bag = root / "bag.mcap";
  std::string log;
  ASSERT_EQ(RunSeatwin("export mcap " + ref + " --out " + bag.string(), &log), 0) << log;
  const std::uintmax_t bag_size = fs::file_size(bag);
  for (const std::string& fault :
       {"after=" + std::to_string(bag_size / 2), std::string("flush=1"), std::string("close")}) {
    const fs::path failed = root / "failed.mcap";
    ScopedFault f("failed.mcap:" + fault);
    const int rc = RunSeatwin("export mcap " + ref + " --out " + failed.string(), &log);
    ExpectClearWriteError(rc, log, "failed.mcap", "export, " + fault + ": ");
    EXPECT_FALSE(fs::exists(failed)) << fault;
    EXPECT_FALSE(fs::exists(failed.string() + ".tmp")) << fault;
  }
  const fs::path imported = root / "imported", slam = root / "slam";
  ASSERT_EQ(RunSeatwin("import mcap " + bag.string() + " --out " + imported.string(), &log), 0) << log;
  ASSERT_EQ(RunSeatwin("slam " + imported.string() + " --out " + slam.string(), &log), 0) << log;
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"import mcap " + bag.string() + " --out ", imported.string()},
      {"slam " + imported.string() + " --out ", slam.string()}};
  for (const auto& [command, reference] : commands) {
    std::size_t k = 0;
    for (const auto& [rel, size] : FilesOf(reference)) {
      if (rel.rfind("report/", 0) == 0 || (command[0] == 's' && rel.rfind("est/", 0) != 0 && rel != "manifest.json"))
        continue;  // (slam writes est/ and its manifest; the rest of its run is the dataset's, copied)
      const std::string fault = rel + ":" + KthFault(k++, size);
      const fs::path out = root / "failed";
      ScopedFault f(fault);
      const int rc = RunSeatwin(command + out.string(), &log);
      ExpectClearWriteError(rc, log, rel, command.substr(0, command.find(' ')) + ", " + fault + ": ");
      EXPECT_FALSE(fs::exists(out)) << fault;
      EXPECT_FALSE(fs::exists(out.string() + ".partial")) << fault;
    }
    EXPECT_GE(k, 3u) << command;
  }
}

TEST(Faults, ReadOnlyOutputParentIsAClearError) {
  const fs::path root = FreshTempDir("fault_readonly");
  const fs::path parent = root / "readonly";
  fs::create_directories(parent);
  fs::permissions(root, fs::perms::all);  // (nobody must reach it)
  fs::permissions(parent, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                              fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  ChildOptions o;
  o.drop_root = true;  // root ignores permissions: the run is nobody's
  const int rc = Wait(StartRun(parent / "run", root / "log.txt", o));
  const std::string log = Slurp(root / "log.txt");
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("cannot create the run directory: Permission denied"), std::string::npos) << log;
  EXPECT_TRUE(fs::is_empty(parent));
}

TEST(Faults, OutputParentThatIsAFileIsAClearError) {
  const fs::path root = FreshTempDir("fault_notdir");
  std::ofstream(root / "afile") << "user data\n";
  const int rc = Wait(StartRun(root / "afile" / "run", root / "log.txt"));
  const std::string log = Slurp(root / "log.txt");
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("cannot create the run directory: Not a directory"), std::string::npos) << log;
  EXPECT_EQ(Slurp(root / "afile"), "user data\n");
}

TEST(Faults, MissingOutputParentsAreCreated) {  // (documented: --out a/b/c makes a and b, as mkdir -p)
  const fs::path root = FreshTempDir("fault_missing");
  ASSERT_EQ(Wait(StartRun(root / "a" / "b" / "run", root / "log.txt")), 0) << Slurp(root / "log.txt");
  ExpectAbsentOrComplete(root / "a" / "b" / "run", "missing parents");
  EXPECT_TRUE(fs::exists(root / "a" / "b" / "run"));
}

}  // namespace
}  // namespace seatwin::test
