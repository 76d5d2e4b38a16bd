// docs/dataset.md against what seatwin writes and refuses: the documented PLY columns are those of every PLY a
// short run (and `seatwin slam` on it) writes, and a poisoned or incomplete run is refused by `seatwin slam`
// with a located error (exit 2) instead of a silently wrong map.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// a PLY's columns: "float x", "int submap", … in header order
std::vector<std::string> PlyColumns(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::string> cols;
  std::string line;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string word, type, name;
    ls >> word >> type >> name;
    if (word == "property") cols.push_back(type + " " + name);
  }
  return cols;
}

// a documented column list: "`x y z [truth_dist_m]`" → {name, optional}
std::vector<std::pair<std::string, bool>> DocColumns(std::string cell, const std::string& type) {
  std::erase(cell, '`');
  std::istringstream ss(cell);
  std::vector<std::pair<std::string, bool>> cols;
  for (std::string w; ss >> w;) {
    const bool optional = w.front() == '[' && w.back() == ']';
    cols.emplace_back(type + " " + (optional ? w.substr(1, w.size() - 2) : w), optional);
  }
  return cols;
}

// the table of docs/dataset.md's "Point clouds (PLY)" section: file → documented columns, floats then ints
std::map<std::string, std::vector<std::pair<std::string, bool>>> DocumentedPlys() {
  std::istringstream doc(Slurp(SourceDir() / "docs/dataset.md"));
  std::map<std::string, std::vector<std::pair<std::string, bool>>> out;
  std::string line;
  bool in_section = false;
  while (std::getline(doc, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Point clouds (PLY)";
    if (!in_section || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream row(line.substr(1));
    for (std::string c; std::getline(row, c, '|');) cells.push_back(c);
    if (cells.size() < 3 || cells[0].find(".ply") == std::string::npos) continue;
    std::string file = cells[0];
    std::erase(file, '`'), std::erase(file, ' ');
    auto cols = DocColumns(cells[1], "float");
    for (auto& c : DocColumns(cells[2], "int")) cols.push_back(c);
    out[file] = cols;
  }
  return out;
}

// whether `written` is `documented` with some of its optional columns left out
bool Matches(const std::vector<std::string>& written, const std::vector<std::pair<std::string, bool>>& documented) {
  std::size_t w = 0;
  for (const auto& [name, optional] : documented) {
    if (w < written.size() && written[w] == name) ++w;
    else if (!optional) return false;
  }
  return w == written.size();
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// every PLY under `run` (relative path → columns)
std::map<std::string, std::vector<std::string>> WrittenPlys(const fs::path& run) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& e : fs::recursive_directory_iterator(run))
    if (e.is_regular_file() && e.path().extension() == ".ply")
      out[fs::relative(e.path(), run).string()] = PlyColumns(e.path());
  return out;
}

// one short run of the embedded default (multibeam, submaps, SLAM) shared by the tests below
class DatasetDoc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshTempDir("dataset_doc"));
    std::string yaml;
    ASSERT_EQ(RunSeatwin("default-scenario", &yaml), 0);
    const std::size_t at = yaml.find("duration_s: 1200.0");
    ASSERT_NE(at, std::string::npos) << yaml;
    yaml.replace(at, 18, "duration_s: 240.0");
    Spit(*dir_ / "short.yaml", yaml);
    std::string out;
    ASSERT_EQ(RunSeatwin("run " + (*dir_ / "short.yaml").string() + " --quiet --threads 2 --out " + Run().string(), &out),
              0)
        << out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Run() { return *dir_ / "run"; }
  // a copy of the run to damage (a fresh path each time)
  static fs::path CopyOfRun(const std::string& name) {
    const fs::path copy = *dir_ / name;
    fs::copy(Run(), copy, fs::copy_options::recursive);
    return copy;
  }
  static fs::path* dir_;
};
fs::path* DatasetDoc::dir_ = nullptr;

TEST_F(DatasetDoc, DocumentedPlyColumnsAreThoseWritten) {
  const auto documented = DocumentedPlys();
  ASSERT_FALSE(documented.empty()) << "no PLY table in docs/dataset.md's \"Point clouds (PLY)\" section";
  // the run's PLYs, then those of `seatwin slam` on it (its maps carry no distance to the truth)
  std::string out;
  const fs::path slam = *dir_ / "slam_out";
  ASSERT_EQ(RunSeatwin("slam " + Run().string() + " --out " + slam.string(), &out), 0) << out;
  for (const fs::path& run : {Run(), slam}) {
    const auto written = WrittenPlys(run);
    for (const auto& [file, cols] : written) {
      const auto d = documented.find(file);
      if (d == documented.end()) {
        ADD_FAILURE() << run << ": " << file << " is written but not documented in docs/dataset.md";
        continue;
      }
      EXPECT_TRUE(Matches(cols, d->second)) << run << ": " << file << " has columns " << Join(cols);
    }
    if (run != Run()) continue;
    for (const auto& [file, cols] : documented) {
      EXPECT_TRUE(written.count(file)) << file << " not written by the run";
    }
  }
  // the optional distance is in the run's maps, not in those of `seatwin slam`
  EXPECT_EQ(PlyColumns(Run() / "est/slam_map.ply").size(), 5u);
  EXPECT_EQ(PlyColumns(slam / "est/slam_map.ply").size(), 4u);
}

TEST_F(DatasetDoc, SlamRefusesANanInTheDvlStreamNamingItsPlace) {
  const fs::path run = CopyOfRun("nan_run");
  const fs::path dvl = run / "sensors/dvl/dvl.csv";
  std::string text = Slurp(dvl);
  // line 101's vx_S_mps (its 4th field) becomes nan
  std::size_t at = 0;
  for (int l = 1; l < 101; ++l) at = text.find('\n', at) + 1;
  const std::size_t bol = at;
  for (int f = 0; f < 3; ++f) at = text.find(',', at) + 1;
  text.replace(at, text.find(',', at) - at, "nan");
  Spit(dvl, text);
  std::string out;
  const fs::path slam = *dir_ / "nan_slam";  // (today: exit 0, a NaN trajectory and one submap)
  EXPECT_EQ(RunSeatwin("slam " + run.string() + " --out " + slam.string(), &out), 2) << out;
  EXPECT_NE(out.find(dvl.string() + ":101:" + std::to_string(at - bol + 1) +
                     ": key 'vx_S_mps': expected a finite number, found 'nan'"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(slam));
}

TEST_F(DatasetDoc, SlamRefusesARunWithAListedStreamMissing) {
  const fs::path run = CopyOfRun("missing_run");
  fs::remove(run / "sensors/depth/depth.csv");
  std::string out;
  const fs::path slam = *dir_ / "missing_slam";  // (today: exit 0, dead reckoning without depth)
  EXPECT_EQ(RunSeatwin("slam " + run.string() + " --out " + slam.string(), &out), 2) << out;
  EXPECT_NE(out.find((run / "manifest.json").string() + ":"), std::string::npos) << out;
  EXPECT_NE(out.find("key 'streams': expected the listed file 'sensors/depth/depth.csv' in the run, found no such file"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(slam));
}

}  // namespace
}  // namespace seatwin::test
