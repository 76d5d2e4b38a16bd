#include "test_utils/cli.h"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace seatwin::test {

namespace fs = std::filesystem;

std::string SeatwinBinary() {
  const char* p = std::getenv("SEATWIN_BINARY");
  return p ? p : SEATWIN_TEST_BINARY;
}

fs::path SourceDir() {
  const char* p = std::getenv("SEATWIN_SOURCE_DIR");
  return p ? fs::path(p) : fs::path(SEATWIN_TEST_SOURCE_DIR);
}

namespace {

// runs a shell command line with stdout/stderr captured; returns the exit code (-1 if it did not exit)
int RunCaptured(const std::string& cmd, std::string* output) {
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::string out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

int RunSeatwin(const std::string& args, std::string* output) {
  return RunCaptured(SeatwinBinary() + " " + args + " 2>&1", output);
}

int RunSeatwinIn(const fs::path& cwd, const std::string& args, std::string* output) {
  return RunCaptured("cd '" + cwd.string() + "' && " + SeatwinBinary() + " " + args + " 2>&1", output);
}

std::string ReadFileBytes(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

fs::path FreshTempDir(const std::string& name) {
  // one folder per build tree (named by a hash of its binary's path): two checkouts testing at once never share
  // one, and a rerun reuses its own
  const std::size_t tree = std::hash<std::string>{}(SeatwinBinary()) % 1000000;
  const fs::path d = fs::temp_directory_path() / ("seatwin_test_" + name + "_" + std::to_string(tree));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

namespace {

std::string Slurp(const fs::path& p, bool drop_timestamp) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!drop_timestamp) return ss.str();
  std::string out, line;
  while (std::getline(ss, line))
    if (line.find("\"created_utc\"") == std::string::npos) out += line + "\n";
  return out;
}

std::set<std::string> Files(const fs::path& root) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files.insert(fs::relative(e.path(), root).string());
  return files;
}

}  // namespace

std::vector<std::string> DiffRunDirs(const fs::path& a, const fs::path& b) {
  std::vector<std::string> diffs;
  const auto fa = Files(a), fb = Files(b);
  for (const auto& f : fa)
    if (!fb.count(f)) diffs.push_back(f + " (only in " + a.string() + ")");
  for (const auto& f : fb)
    if (!fa.count(f)) diffs.push_back(f + " (only in " + b.string() + ")");
  for (const auto& f : fa) {
    if (!fb.count(f)) continue;
    const bool manifest = f == "manifest.json";
    if (Slurp(a / f, manifest) != Slurp(b / f, manifest)) diffs.push_back(f);
  }
  return diffs;
}

int RunScenarioText(const std::filesystem::path& dir, const std::string& scenario_yaml,
                    const std::filesystem::path& run, std::string* output) {
  const std::filesystem::path file = dir / "scenario.yaml";
  std::ofstream(file) << scenario_yaml;
  return RunSeatwin("run " + file.string() + " --quiet --threads 2 --no-report --out " + run.string(), output);
}

}  // namespace seatwin::test
