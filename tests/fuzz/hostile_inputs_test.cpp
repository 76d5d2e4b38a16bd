// Hostile inputs get limits, not crashes or swapping (issue 25, docs/reliability.md): each is refused up
// front with a located sim::InputError naming the limit, before any allocation sized by its declarations.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mcap/export.h"
#include "mcap/import.h"
#include "mcap/reader.h"
#include "scenarios/scenario.h"
#include "scenes/gltf_io.h"
#include "sim/error.h"
#include "sim/input_limits.h"

namespace seatwin {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("seatwin_hostile_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path WriteText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// the error of `f()` (fails the test when nothing or something else is thrown)
template <class F>
sim::InputError ErrorOf(F f) {
  try {
    f();
  } catch (const sim::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no sim::InputError";
  return sim::InputError(sim::FileLocation{}, "none");
}

// a .gltf of one triangle primitive whose POSITION accessor declares `count` vertices over a 36-byte
// embedded buffer (3 vertices), and an optional `extras` text for the node
std::string TriangleGltf(const std::string& count, const std::string& buffer_uri = "",
                         const std::string& extras = "{}") {
  const std::string uri = buffer_uri.empty() ? "data:application/octet-stream;base64,"
                                               "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"
                                             : buffer_uri;
  return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"extras":)" + extras +
         R"(}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" +
         count +
         R"(,"type":"VEC3"}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
         R"("buffers":[{"byteLength":36,"uri":")" +
         uri + R"("}]})";
}

TEST(HostileGltf, TheValidTriangleLoads) {  // (the fixture itself is a good file)
  const fs::path f = WriteText(TempDir("ok") / "t.gltf", TriangleGltf("3"));
  const scenes::Scene s = scenes::ImportGltf(f.string());
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].mesh.vertices.size(), 3u);
}

TEST(HostileGltf, BillionDeclaredVerticesAreRefusedByTheElementLimit) {
  const fs::path f = WriteText(TempDir("1e9") / "t.gltf", TriangleGltf("1000000000"));
  const sim::InputError e = ErrorOf([&] { scenes::ImportGltf(f.string()); });
  EXPECT_EQ(e.where().file, f.string());
  EXPECT_NE(std::string(e.what()).find("kMaxGltfAccessorElements = 100000000"), std::string::npos) << e.what();
}

TEST(HostileGltf, AccessorPastItsBufferIsRefused) {
  const fs::path f = WriteText(TempDir("past") / "t.gltf", TriangleGltf("4"));
  const sim::InputError e = ErrorOf([&] { scenes::ImportGltf(f.string()); });
  EXPECT_NE(std::string(e.what()).find("reads past the end of its buffer (48 > 36 bytes)"), std::string::npos)
      << e.what();
}

TEST(HostileGltf, DeepJsonNestingIsRefusedWithItsLineAndColumn) {
  // 200000 nested arrays in a node's extras: tinygltf converts extras recursively (a stack overflow before)
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const fs::path f = WriteText(TempDir("deep") / "t.gltf", TriangleGltf("3", "", deep));
  const sim::InputError e = ErrorOf([&] { scenes::ImportGltf(f.string()); });
  EXPECT_EQ(e.where().line, 1);
  EXPECT_GT(e.where().column, 0);
  EXPECT_NE(std::string(e.what()).find("kMaxJsonDepth = 128"), std::string::npos) << e.what();
}

TEST(HostileGltf, ExternalBufferThatIsADeviceIsRefused) {
  // (tinygltf joins even an absolute uri to the file's folder: a symbolic link reaches the device)
  const fs::path dir = TempDir("dev");
  fs::create_symlink("/dev/zero", dir / "zero.bin");
  const fs::path f = WriteText(dir / "t.gltf", TriangleGltf("3", "zero.bin"));
  const sim::InputError e = ErrorOf([&] { scenes::ImportGltf(f.string()); });
  EXPECT_EQ(e.where().file, f.string());
  EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
}

TEST(HostileGltf, GltfPathThatIsNotARegularFileIsRefused) {
  const sim::InputError e = ErrorOf([&] { scenes::ImportGltf("/dev/zero"); });
  EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
}

// ---- YAML

sim::InputError ScenarioError(const std::string& yaml) {
  return ErrorOf([&] { scenarios::LoadScenarioString(yaml, "s.yaml", "."); });
}

TEST(HostileYaml, DeepNestingIsRefusedAtTheNodeOverTheLimit) {
  // (yaml-cpp itself gives up near 1000 levels, as a bare "syntax error")
  const std::string yaml = "schema_version: 1\nrandom_seed: 1\nname: " + std::string(100, '[') + "x" +
                           std::string(100, ']') + "\n";
  const sim::InputError e = ScenarioError(yaml);
  EXPECT_EQ(e.where().file, "s.yaml");
  EXPECT_EQ(e.where().line, 3);
  EXPECT_EQ(e.where().column, 7 + 64);  // the 65th bracket (depth 1 is the root mapping)
  EXPECT_NE(std::string(e.what()).find("kMaxYamlDepth = 64"), std::string::npos) << e.what();
}

TEST(HostileYaml, BillionLaughsOfAliasesIsRefusedQuickly) {
  std::string yaml = "schema_version: 1\nrandom_seed: 1\nl0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k <= 9; ++k) {
    const std::string p = "*l" + std::to_string(k - 1);
    yaml += "l" + std::to_string(k) + ": &l" + std::to_string(k) + " [" + p;
    for (int i = 1; i < 10; ++i) yaml += ", " + p;
    yaml += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const sim::InputError e = ScenarioError(yaml);  // 10^10 nodes once expanded
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_GE(e.where().line, 3);  // (an expanded alias is located at its anchor)
  EXPECT_NE(std::string(e.what()).find("kMaxYamlNodes = 1000000"), std::string::npos) << e.what();
}

TEST(HostileYaml, HugeSequenceIsRefusedByTheNodeLimit) {
  // a sequence of 1001 lists of 1000: 1.001·10^6 nodes in 12 kB (a literal one that long is refused by
  // kMaxScenarioFileBytes past 16 MiB, and takes yaml-cpp seconds to parse below it)
  std::string yaml = "schema_version: 1\nrandom_seed: 1\nk: &k [0";
  for (int i = 1; i < 1000; ++i) yaml += ",0";
  yaml += "]\nexpect: [*k";
  for (int i = 1; i < 1001; ++i) yaml += ", *k";
  yaml += "]\n";
  const sim::InputError e = ScenarioError(yaml);
  EXPECT_EQ(e.where().line, 3);
  EXPECT_NE(std::string(e.what()).find("kMaxYamlNodes"), std::string::npos) << e.what();
}

TEST(HostileYaml, AComplexKeyIsALocatedErrorNotACrash) {
  // found by fuzz_scenario: `? objects:` (a mapping as a key) escaped as yaml-cpp's TypedBadConversion
  for (const char* key : {"? objects:\n    - x\n  : 1\n", "? [a, b]\n  : 1\n"}) {
    const sim::InputError e = ScenarioError(std::string("schema_version: 1\nrandom_seed: 1\nname: x\nworld:\n  ") +
                                            key);
    EXPECT_EQ(e.where().line, 5) << e.what();
    EXPECT_NE(std::string(e.what()).find("a key that is a plain name"), std::string::npos) << e.what();
  }
}

TEST(HostileYaml, TextThatIsNotUtf8IsRefusedAtItsByte) {
  // found by fuzz_scenario: a 0xFF in a description loaded, was saved as U+FFFD and so did not load back equal;
  // then a NUL in a metric name. Bad UTF-8 (a stray byte, a truncated, overlong, surrogate or > U+10FFFF
  // sequence), and characters YAML does not allow (NUL, other C0 controls, DEL, C1 controls, U+FFFE)
  const std::vector<std::string> bads = {
      "\xFF", "\xC3", "\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", std::string(1, '\0'),
      "\x01", "\x7F", "\xC2\x80", "\xEF\xBF\xBE"};
  for (const std::string& bad : bads) {
    const std::string yaml = std::string("schema_version: 1\nrandom_seed: 1\ndescription: \"ab") + bad + "\"\n";
    const sim::InputError e = ScenarioError(yaml);
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 17);  // the bad byte, after `description: "ab`
    EXPECT_NE(std::string(e.what()).find("expected printable UTF-8"), std::string::npos) << e.what();
  }
  // well-formed UTF-8 of 2, 3 and 4 bytes and a tab load, and save and load back to themselves
  const std::string text = "\tGu\xC3\xADxols 3\xC2\xB0 \xE2\x80\x94 \xF0\x9F\x90\x9F";
  const scenarios::Scenario s = scenarios::LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\ndescription: \"" + text + "\"\n", "s.yaml", ".");
  EXPECT_EQ(s.description, text);
  EXPECT_TRUE(scenarios::LoadScenarioString(scenarios::SaveScenario(s), "again.yaml", ".") == s);
}

TEST(HostileYaml, FileOverTheSizeLimitIsRefusedBeforeParsing) {
  const std::string yaml = "schema_version: 1\nrandom_seed: 1\n#" + std::string(sim::kMaxScenarioFileBytes, 'x');
  const sim::InputError e = ScenarioError(yaml);
  EXPECT_NE(std::string(e.what()).find("kMaxScenarioFileBytes = 16777216"), std::string::npos) << e.what();
  const fs::path f = WriteText(TempDir("big") / "big.yaml", yaml);
  const sim::InputError e2 = ErrorOf([&] { scenarios::LoadScenarioFile(f); });
  EXPECT_EQ(e2.where().file, f.string());
  EXPECT_NE(std::string(e2.what()).find("kMaxScenarioFileBytes"), std::string::npos) << e2.what();
}

TEST(HostileYaml, TheRepositorysScenariosAreFarInsideTheLimits) {
  // the limits must not refuse a real scenario: the largest of the repository loads
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(SEATWIN_TEST_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(scenarios::LoadScenarioFile(entry.path())) << entry.path();
  }
}

// ---- sizes declared by a scenario

TEST(HostileScenario, SeabedOfATrillionTrianglesIsRefusedAtItsKey) {
  // 10^6 × 10^6 cells of 1 m: 2·10^12 triangles
  const sim::InputError e = ScenarioError(
      "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: bed\n      seabed:\n"
      "        extent_m: [1000000, 1000000]\n        resolution_m: 1\n");
  EXPECT_EQ(e.where().line, 8);
  EXPECT_EQ(e.key_path(), "world.objects[0].seabed.resolution_m");
  EXPECT_NE(std::string(e.what()).find("at most 20000 cells per side"), std::string::npos) << e.what();
}

TEST(HostileScenario, HundredMillionBeamsAreRefusedAtTheKey) {
  const sim::InputError e = ScenarioError(
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    beam_count: 100000000\n");
  EXPECT_EQ(e.where().line, 5);
  EXPECT_EQ(e.key_path(), "sensors.mbes.beam_count");
  EXPECT_NE(std::string(e.what()).find("[1, 4096]"), std::string::npos) << e.what();
}

// a chunk of our own zstd export whose uncompressed_size field says 1 GiB (found by fuzz_mcap: a size field
// of gigabytes in an 18 kB bag, zero-filled before decompression, timed out; regressions/mcap/)
TEST(HostileMcap, ChunkClaimingAGigabyteUncompressedIsRefusedBeforeItsAllocation) {
  std::ifstream in(std::string(SEATWIN_TEST_SOURCE_DIR) + "/tests/fuzz/corpus/mcap/all_sensors_zstd.mcap",
                   std::ios::binary);
  std::string bag((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(bag.size(), 1000u);
  std::size_t at = 8;  // (after the magic) the records: opcode, length, content; a chunk is opcode 6
  for (std::uint64_t len = 0; at + 9 <= bag.size() && bag[at] != 6; at += 9 + len) std::memcpy(&len, &bag[at + 1], 8);
  ASSERT_LT(at + 9 + 24, bag.size()) << "no chunk in the seed";
  const std::uint64_t gib = std::uint64_t{1} << 30;  // content: start time, end time, uncompressed_size
  std::memcpy(&bag[at + 9 + 16], &gib, 8);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    mcap::DecodeMcap(bag, mcap::TopicsYaml(), "topics.yaml", "bomb.mcap");
    ADD_FAILURE() << "read";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bomb.mcap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("kMaxMcapExpansion"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(gib) + " bytes"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

}  // namespace
}  // namespace seatwin
