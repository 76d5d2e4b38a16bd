// The `seatwin scene list|export|preview` contract, through the built executable: exit codes, the files
// written are valid .glb / .png / .exr with the scene's contents, bad input is exit 2 with a located
// message and writes nothing.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "scenes/gltf_io.h"
#include "scenes/scene_utils.h"
#include "scenes/world_config.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

std::vector<unsigned char> Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t Le32(const std::vector<unsigned char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

std::uint32_t Be32(const std::vector<unsigned char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) << 24 | static_cast<std::uint32_t>(b[at + 1]) << 16 |
         static_cast<std::uint32_t>(b[at + 2]) << 8 | static_cast<std::uint32_t>(b[at + 3]);
}

TEST(SceneCli, ListNamesEveryBuiltInWorld) {
  std::string out;
  ASSERT_EQ(RunSeatwin("scene list", &out), 0) << out;
  std::istringstream lines(out);
  std::vector<std::string> names;
  for (std::string line; std::getline(lines, line);) names.push_back(line);
  EXPECT_EQ(names, scenes::BuiltinWorldNames());
  for (const char* required : {"seabed", "pockmarks", "harbour", "pipes", "tank"})
    EXPECT_NE(out.find(required), std::string::npos) << required;
}

TEST(SceneCli, ExportWritesAGlbWithTheWorldsMeshes) {
  const fs::path dir = FreshTempDir("scene_export");
  const fs::path glb = dir / "tank.glb";
  std::string out;
  ASSERT_EQ(RunSeatwin("scene export tank --out " + glb.string(), &out), 0) << out;
  // the GLB container: magic "glTF", version 2, total length = file size, a JSON chunk first
  const std::vector<unsigned char> b = Bytes(glb);
  ASSERT_GE(b.size(), 20u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "glTF");
  EXPECT_EQ(Le32(b, 4), 2u);
  EXPECT_EQ(Le32(b, 8), b.size());
  EXPECT_EQ(std::string(b.begin() + 16, b.begin() + 20), "JSON");
  // its contents: the very objects and triangles the generator builds with the default seed (1)
  const scenes::Scene built = scenes::BuildWorld(scenes::BuiltinWorld("tank"), 1, "", nullptr);
  const scenes::Scene read = scenes::ImportGltf(glb.string());
  ASSERT_EQ(read.objects.size(), built.objects.size());
  EXPECT_EQ(scenes::TriangleCount(read), scenes::TriangleCount(built));
  for (std::size_t i = 0; i < built.objects.size(); ++i) {
    EXPECT_EQ(read.objects[i].name, built.objects[i].name);
    ASSERT_EQ(read.objects[i].mesh.vertices.size(), built.objects[i].mesh.vertices.size());
    EXPECT_EQ(read.objects[i].mesh.vertices.front(), built.objects[i].mesh.vertices.front());
  }
  EXPECT_NE(out.find(std::to_string(scenes::TriangleCount(built)) + " triangles"), std::string::npos) << out;
}

TEST(SceneCli, PreviewWritesAPngOfTheAskedSizeAndAnExr) {
  const fs::path dir = FreshTempDir("scene_preview");
  const fs::path png = dir / "pipes.png", exr = dir / "pipes.exr";
  std::string out;
  ASSERT_EQ(
      RunSeatwin("scene preview pipes --out " + png.string() + " --exr " + exr.string() + " --width 64 --height 40",
                 &out),
      0)
      << out;
  // PNG signature, then the IHDR chunk with width and height (big endian)
  const std::vector<unsigned char> p = Bytes(png);
  ASSERT_GE(p.size(), 24u);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(signature, signature + 8, p.begin()));
  EXPECT_EQ(std::string(p.begin() + 12, p.begin() + 16), "IHDR");
  EXPECT_EQ(Be32(p, 16), 64u);
  EXPECT_EQ(Be32(p, 20), 40u);
  // OpenEXR magic number 20000630 (little endian)
  const std::vector<unsigned char> e = Bytes(exr);
  ASSERT_GE(e.size(), 8u);
  EXPECT_EQ(Le32(e, 0), 20000630u);
}

TEST(SceneCli, UnknownWorldIsExitTwoNamingTheChoicesAndWritesNothing) {
  const fs::path dir = FreshTempDir("scene_bad_name");
  std::string out;
  EXPECT_EQ(RunSeatwin("scene preview atlantis --out " + (dir / "a.png").string(), &out), 2);
  EXPECT_NE(out.find("found 'atlantis'"), std::string::npos) << out;
  EXPECT_NE(out.find("expected a built-in world name (seabed, pockmarks, harbour, pipes, tank"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "a.png"));
  EXPECT_EQ(RunSeatwin("scene export atlantis --out " + (dir / "a.glb").string(), &out), 2);
  EXPECT_NE(out.find("found 'atlantis'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "a.glb"));
}

TEST(SceneCli, BadOutputsAndOptionsAreExitTwo) {
  const fs::path dir = FreshTempDir("scene_bad_out");
  std::string out;
  // a folder that does not exist: a clean error naming the file (not a silent success)
  const std::string missing = (dir / "no" / "such" / "dir" / "t.glb").string();
  EXPECT_EQ(RunSeatwin("scene export tank --out " + missing, &out), 2);
  EXPECT_NE(out.find(missing + ": cannot open the .glb file for writing"), std::string::npos) << out;
  // an image format nobody writes
  EXPECT_EQ(RunSeatwin("scene preview tank --width 16 --height 16 --out " + (dir / "t.xyz").string(), &out), 2);
  EXPECT_NE(out.find("t.xyz"), std::string::npos) << out;
  // --out is required; a size below the minimum
  EXPECT_EQ(RunSeatwin("scene export tank", &out), 2);
  EXPECT_EQ(RunSeatwin("scene preview tank --width 2 --out " + (dir / "t.png").string(), &out), 2);
  EXPECT_FALSE(fs::exists(dir / "t.png"));
  // a scenario whose world section is wrong: located at file:line:col
  std::ofstream(dir / "w.yaml") << "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n"
                                   "    - name: bed\n      seabed: {extent_m: [50, 50], resolution_m: -1}\n";
  EXPECT_EQ(RunSeatwin("scene export " + (dir / "w.yaml").string() + " --out " + (dir / "w.glb").string(), &out), 2);
  EXPECT_NE(out.find("w.yaml:6:"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "w.glb"));
}

}  // namespace
}  // namespace seatwin::test
