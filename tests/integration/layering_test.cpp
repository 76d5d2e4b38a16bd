// The layering check itself must be able to fail: planted violations are caught, and it sees every file.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

/// Runs `command` through the shell; returns its exit code and (if `output`) its stdout.
int Shell(const std::string& command, std::string* output = nullptr) {
  FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  std::string text;
  while (const size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  const int status = pclose(pipe);
  if (output != nullptr) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int CheckLayers(const fs::path& root, std::string* output = nullptr) {
  return Shell("/usr/bin/python3 " + (SourceDir() / "tools/check_layers.py").string() + " " + root.string(), output);
}

void Plant(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

TEST(Layering, RealTreeIsClean) {
  std::string output;
  EXPECT_EQ(CheckLayers(SourceDir(), &output), 0) << output;
}

TEST(Layering, CountsEveryTrackedFile) {
  std::string listed;
  if (Shell("git -C " + SourceDir().string() + " ls-files '*.h' '*.cpp' | wc -l", &listed) != 0 ||
      std::atoi(listed.c_str()) == 0) {
    GTEST_SKIP() << "the source tree is not a git checkout";
  }
  std::string output;
  CheckLayers(SourceDir(), &output);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m, std::regex(R"(check_layers: (\d+) files)"))) << output;
  EXPECT_EQ(std::stoi(m[1]), std::atoi(listed.c_str())) << output;
}

TEST(Layering, PlantedViolationsAreCaught) {
  const fs::path root = FreshTempDir("layering");
  Plant(root / "slam/ok.cpp", "#include \"sim/pose.h\"\n");
  Plant(root / "tools/seatwin/ok.cpp", "#include \"scenarios/runner.h\"\n#include \"tools/seatwin/command.h\"\n");
  Plant(root / "bench/ok.cpp", "#include \"render/ray_scene.h\"\n");
  Plant(root / "tests/slam/ok.cpp", "#include \"bench/picp_pairs.h\"\n#include \"test_utils/cli.h\"\n");
  Plant(root / "tests/test_utils/cli.h", "\n");
  std::string output;
  EXPECT_EQ(CheckLayers(root, &output), 0) << output;
  EXPECT_NE(output.find("check_layers: 5 files, 0 violations"), std::string::npos) << output;

  const auto expect_caught = [&](const fs::path& file, const std::string& text) {
    Plant(root / file, text);
    std::string why;
    EXPECT_EQ(CheckLayers(root, &why), 1) << file << ":\n" << why;
    fs::remove(root / file);
    EXPECT_EQ(CheckLayers(root), 0) << "after removing " << file;
  };
  expect_caught("slam/bad.cpp", "#include \"scenes/scene.h\"\n");                 // slam may include only sim
  expect_caught("sim/bad.h", "#include \"render/ray_scene.h\"\n");                // a lower layer including a higher
  expect_caught("sim/bad2.h", "#include \"slam/picp.h\"\n");                      // sim is the bottom
  expect_caught("tools/seatwin/bad.cpp", "#include \"bench/timing.h\"\n");        // seatwin execs seatwin-bench
  expect_caught("bench/bad.cpp", "#include \"tools/seatwin/command.h\"\n");       // bench is beside tools
  expect_caught("tests/sim/bad.cpp", "#include \"tools/seatwin/command.h\"\n");   // tests use no tools internals
  expect_caught("eval/bad.cpp", "#include \"scenarios/runner.h\"\n");             // eval is below scenarios
  expect_caught("newfolder/a.cpp", "\n");                                         // a folder without a rule
  expect_caught("stray.h", "\n");                                                 // a file at the root
  expect_caught("sim/bare.cpp", "#include \"nowhere.h\"\n");                      // an include that names no module
  expect_caught("sensors/bad.cpp", "#include <embree3/rtcore.h>\n");              // Embree only behind RayScene
  expect_caught("scenarios/bad.cpp", "#include \"render/embree_internal.h\"\n");  // nor the adapter's internals
  expect_caught("optics/bad.cpp", "#include <opencv2/core.hpp>\n");  // OpenCV only in optics/calib_camera_in_air.cpp
}

}  // namespace
}  // namespace seatwin::test
