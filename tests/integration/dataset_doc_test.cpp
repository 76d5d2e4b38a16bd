// docs/dataset.md against what seatwin writes and refuses: the documented PLY columns are those of every PLY a
// short run (and `seatwin slam` on it) writes, and a poisoned or incomplete run is refused by `seatwin slam`
// with a located error (exit 2) instead of a silently wrong map.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "sim/dataset.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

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
  std::istringstream doc(sim::ReadFile(SourceDir() / "docs/dataset.md"));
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
    if (w < written.size() && written[w] == name)
      ++w;
    else if (!optional)
      return false;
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

// a short run of the embedded default (multibeam, submaps, SLAM); one test, since a run costs ~12 s (its report)
TEST(DatasetDoc, AShortRunWritesTheDocumentedPlysAndSlamRefusesItsPoisonedCopies) {
  const fs::path dir = FreshTempDir("dataset_doc"), run = dir / "run";
  std::string yaml, out;
  ASSERT_EQ(RunSeatwin("default-scenario", &yaml), 0);
  const std::size_t at_duration = yaml.find("duration_s: 1200.0");
  ASSERT_NE(at_duration, std::string::npos) << yaml;
  yaml.replace(at_duration, 18, "duration_s: 240.0");
  Spit(dir / "short.yaml", yaml);
  ASSERT_EQ(RunSeatwin("run " + (dir / "short.yaml").string() + " --quiet --threads 2 --out " + run.string(), &out), 0)
      << out;

  {
    SCOPED_TRACE("the PLY columns of docs/dataset.md are those written");
    const auto documented = DocumentedPlys();
    EXPECT_FALSE(documented.empty()) << "no PLY table in docs/dataset.md's \"Point clouds (PLY)\" section";
    // the run's PLYs, then those of `seatwin slam` on it (its maps carry no distance to the truth)
    const fs::path slam = dir / "slam_out";
    EXPECT_EQ(RunSeatwin("slam " + run.string() + " --out " + slam.string(), &out), 0) << out;
    for (const fs::path& r : {run, slam}) {
      const auto written = WrittenPlys(r);
      for (const auto& [file, cols] : written) {
        const auto d = documented.find(file);
        if (d == documented.end()) {
          ADD_FAILURE() << r << ": " << file << " is written but not documented in docs/dataset.md";
          continue;
        }
        EXPECT_TRUE(Matches(cols, d->second)) << r << ": " << file << " has columns " << Join(cols);
      }
      if (r != run) continue;
      for (const auto& [file, cols] : documented) {
        EXPECT_TRUE(written.count(file)) << file << " not written by the run";
      }
    }
    // the optional distance is in the run's maps, not in those of `seatwin slam`
    EXPECT_EQ(PlyColumns(run / "est/slam_map.ply").size(), 5u);
    EXPECT_EQ(PlyColumns(slam / "est/slam_map.ply").size(), 4u);
  }
  {
    SCOPED_TRACE("a nan in one DVL field: exit 2 naming file:line:col (today: exit 0, a NaN trajectory)");
    const fs::path copy = dir / "nan_run";
    fs::copy(run, copy, fs::copy_options::recursive);
    const fs::path dvl = copy / "sensors/dvl/dvl.csv";
    std::string text = sim::ReadFile(dvl);
    std::size_t at = 0;  // line 101's vx_S_mps, its 4th field
    for (int l = 1; l < 101; ++l) at = text.find('\n', at) + 1;
    const std::size_t bol = at;
    for (int f = 0; f < 3; ++f) at = text.find(',', at) + 1;
    text.replace(at, text.find(',', at) - at, "nan");
    Spit(dvl, text);
    const fs::path slam = dir / "nan_slam";
    EXPECT_EQ(RunSeatwin("slam " + copy.string() + " --out " + slam.string(), &out), 2) << out;
    EXPECT_NE(out.find(dvl.string() + ":101:" + std::to_string(at - bol + 1) +
                       ": key 'vx_S_mps': expected a finite number, found 'nan'"),
              std::string::npos)
        << out;
    EXPECT_FALSE(fs::exists(slam));
  }
  {
    SCOPED_TRACE("a listed stream missing: exit 2 naming the manifest (today: exit 0, dead reckoning without it)");
    const fs::path copy = dir / "missing_run";
    fs::copy(run, copy, fs::copy_options::recursive);
    fs::remove(copy / "sensors/depth/depth.csv");
    const fs::path slam = dir / "missing_slam";
    EXPECT_EQ(RunSeatwin("slam " + copy.string() + " --out " + slam.string(), &out), 2) << out;
    EXPECT_NE(out.find((copy / "manifest.json").string() + ":"), std::string::npos) << out;
    EXPECT_NE(out.find("key 'streams': expected the listed file 'sensors/depth/depth.csv' in the run, found no "
                       "such file"),
              std::string::npos)
        << out;
    EXPECT_FALSE(fs::exists(slam));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::test
