// validate = run (issue 15): `seatwin validate` exits 2 on every scenario `seatwin run` refuses, with the
// scenario's file:line:col and the full key path, and `run` refuses them before writing anything.
// (Needs scenarios::Preflight wired into `validate` and `Run`, and `--max-memory-gb` on both.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scenes/gltf_io.h"
#include "scenes/mesh_builders.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string GltfScenario(const std::string& asset) {
  return "schema_version: 1\nrandom_seed: 1\nduration_s: 5\nworld:\n  objects:\n    - name: wreck\n      gltf: " +
         asset + "\n      X_WO: {translation_m: [0, 0, 20]}\n";
}

// `validate` and `run` both exit 2 naming `expected`, and `run` leaves nothing behind
void ExpectRefused(const fs::path& dir, const std::string& yaml, const std::string& expected,
                   const std::string& extra_args = "") {
  const fs::path file = dir / "s.yaml";
  Write(file, yaml);
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + file.string() + extra_args, &out), 2) << out;
  EXPECT_NE(out.find(file.string() + expected), std::string::npos) << out;
  EXPECT_EQ(RunSeatwin("run " + file.string() + " --quiet --out " + (dir / "run").string() + extra_args, &out), 2)
      << out;
  EXPECT_NE(out.find(file.string() + expected), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "run"));
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
}

void WriteBoxGlb(const fs::path& p) {
  scenes::Scene scene;
  scenes::SceneObject box;
  box.name = "box";
  box.mesh = scenes::MakeBox(Eigen::Vector3d(2, 1, 1));
  scene.objects.push_back(box);
  scenes::ExportGlb(scene, p.string());
}

TEST(Validate, TruncatedGlbIsRefused) {
  const fs::path dir = FreshTempDir("validate_truncated");
  WriteBoxGlb(dir / "box.glb");
  fs::resize_file(dir / "box.glb", fs::file_size(dir / "box.glb") / 2);
  ExpectRefused(dir, GltfScenario("box.glb"), ":7:13: key 'world.objects[0].gltf': expected a readable glTF 2.0 file");
}

TEST(Validate, NonGltfAssetIsRefused) {
  const fs::path dir = FreshTempDir("validate_not_gltf");
  Write(dir / "notes.txt", "not a mesh\n");
  ExpectRefused(dir, GltfScenario("notes.txt"), ":7:13: key 'world.objects[0].gltf'");
}

TEST(Validate, SeabedOverTheCellLimitIsRefused) {
  const fs::path dir = FreshTempDir("validate_cells");
  ExpectRefused(dir,
                "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: bed\n      seabed:\n"
                "        extent_m: [12000, 100]\n        resolution_m: 0.5\n",
                ":8:23: key 'world.objects[0].seabed.resolution_m': expected at most 20000 cells per side");
}

TEST(Validate, WorldOverTheMemoryLimitIsRefused) {
  const fs::path dir = FreshTempDir("validate_memory");
  // 10 km × 10 km at 0.5 m: within the cell limit, ≈ 58 GB; `run` died with std::bad_alloc
  ExpectRefused(dir,
                "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: bed\n      seabed:\n"
                "        extent_m: [10000, 10000]\n        resolution_m: 0.5\n",
                ":8:23: key 'world.objects[0].seabed.resolution_m': expected a run that fits in 16 GB (the limit "
                "given; raise it with --max-memory-gb), found an estimated ≈ ",
                " --max-memory-gb 16");
}

TEST(Validate, DuplicateKeyIsRefused) {
  const fs::path dir = FreshTempDir("validate_duplicate");
  ExpectRefused(dir, "schema_version: 1\nrandom_seed: 3\nduration_s: 5\nrandom_seed: 4\n",
                ":4:1: duplicate key 'random_seed' (first at line 2:1)");
}

TEST(Validate, SpeedsOnlySoundSpeedProfileIsAccepted) {
  const fs::path dir = FreshTempDir("validate_ssp");
  Write(dir / "s.yaml",
        "schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    sound_speed_profile:\n"
        "      depth_m: [0, 20, 50]\n      sound_speed_mps: [1510, 1500, 1490]\n");
  std::string out;
  EXPECT_EQ(RunSeatwin("validate " + (dir / "s.yaml").string(), &out), 0) << out;
}

// (every scenarios/reference/*.yaml passes `validate`: the CTest tests validate.* of tests/integration)

}  // namespace
}  // namespace seatwin::test
