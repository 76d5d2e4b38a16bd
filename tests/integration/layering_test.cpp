// The layering check itself must be able to fail: a planted violation is caught.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

int CheckLayers(const fs::path& root) {
  const std::string cmd = "/usr/bin/python3 " + (SourceDir() / "tools/check_layers.py").string() + " " +
                          root.string() + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

TEST(Layering, RealTreeIsClean) { EXPECT_EQ(CheckLayers(SourceDir()), 0); }

TEST(Layering, PlantedViolationsAreCaught) {
  const fs::path root = FreshTempDir("layering");
  fs::create_directories(root / "slam");
  fs::create_directories(root / "sim");
  std::ofstream(root / "slam/ok.cpp") << "#include \"sim/pose.h\"\n";
  EXPECT_EQ(CheckLayers(root), 0);
  std::ofstream(root / "slam/bad.cpp") << "#include \"scenes/scene.h\"\n";  // slam may include only sim
  EXPECT_EQ(CheckLayers(root), 1);
  fs::remove(root / "slam/bad.cpp");
  std::ofstream(root / "sim/bad.h") << "#include \"render/ray_scene.h\"\n";  // a lower layer including a higher
  EXPECT_EQ(CheckLayers(root), 1);
}

}  // namespace
}  // namespace seatwin::test
