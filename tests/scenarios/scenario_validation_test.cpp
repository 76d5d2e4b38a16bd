// Issue 15, the scenario loader's side: duplicate keys are errors, the pre-flight refuses what `run` would
// (bad glTF assets, a seabed over the cell limit, a world that cannot fit in memory) at the scenario's
// file:line:col with the full key path, and a sound-speed profile may be given as speeds only.
#include "scenarios/preflight.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "scenarios/scenario.h"
#include "scenes/gltf_io.h"
#include "scenes/mesh_builders.h"
#include "scenes/seabed.h"
#include "sensors/mbes/sound_speed_profile.h"
#include "sim/error.h"

namespace seatwin::scenarios {
namespace {

namespace fs = std::filesystem;

std::string LoadError(const std::string& yaml) {
  try {
    LoadScenarioString(yaml, "s.yaml", ".");
  } catch (const sim::InputError& e) {
    return e.what();
  }
  return "no error";
}

// a fresh folder for one test's files
fs::path Folder(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("seatwin_validation_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string PreflightError(const Scenario& s, const PreflightOptions& options = {}) {
  try {
    Preflight(s, options);
  } catch (const sim::InputError& e) {
    return e.what();
  }
  return "no error";
}

// ---- sensor rates ----

TEST(SensorRates, FasterThanTheDynamicsIsRefusedAtItsKey) {
  // today: accepted, and two samples share each dynamics step's time stamp, which `seatwin slam` then refuses
  const std::string e = LoadError("schema_version: 1\nrandom_seed: 1\nsensors:\n  ahrs:\n    rate_hz: 200\n");
  EXPECT_NE(e.find("s.yaml:5:14: key 'sensors.ahrs.rate_hz': expected at most vehicle.rate_hz (100 Hz"),
            std::string::npos)
      << e;
  EXPECT_EQ(
      LoadError("schema_version: 1\nrandom_seed: 1\nvehicle: {rate_hz: 200}\nsensors:\n  ahrs:\n    rate_hz: 200\n"),
      "no error");
}

// ---- duplicate keys ----

TEST(DuplicateKeys, TopLevelKeyNamesBothPositions) {
  // today: accepted, the first wins (a run with seed 3)
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 3\nrandom_seed: 4\n"),
            "s.yaml:3:1: duplicate key 'random_seed' (first at line 2:1)");
}

TEST(DuplicateKeys, NestedKeyNamesItsPath) {
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nvehicle:\n  rate_hz: 100\n  rate_hz: 50\n"),
            "s.yaml:5:3: duplicate key 'vehicle.rate_hz' (first at line 4:3)");
}

TEST(DuplicateKeys, SecondMbesBlockIsRefused) {
  // today: the second block (a 64-beam multibeam) is silently ignored
  const std::string yaml =
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    beam_count: 128\n  dvl: {}\n  mbes:\n"
      "    beam_count: 64\n";
  EXPECT_EQ(LoadError(yaml), "s.yaml:7:3: duplicate key 'sensors.mbes' (first at line 4:3)");
}

TEST(DuplicateKeys, InsideListItemsAndFlowMappings) {
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: a\n      tank: {}\n"
                      "    - name: b\n      pipes: {length_m: 3, width_m: 2, length_m: 4}\n"),
            "s.yaml:8:40: duplicate key 'world.objects[1].pipes.length_m' (first at line 8:15)");
  // in a section the schema does not know: still a duplicate (reported before the unknown key)
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nbogus: {a: 1, a: 2}\n"),
            "s.yaml:3:15: duplicate key 'bogus.a' (first at line 3:9)");
}

TEST(DuplicateKeys, DistinctKeysStillLoad) {
  const Scenario s = LoadScenarioString("schema_version: 1\nrandom_seed: 3\nname: a\n", "s.yaml", ".");
  EXPECT_EQ(s.random_seed, 3u);
}

// ---- the pre-flight: assets ----

// a scenario with one glTF object, written next to it
fs::path GltfScenario(const fs::path& dir, const std::string& asset) {
  const fs::path s = dir / "s.yaml";
  Write(s, "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: wreck\n      gltf: " + asset +
               "\n      X_WO: {translation_m: [0, 0, 20]}\n");
  return s;
}

void WriteBox(const fs::path& glb) {
  scenes::Scene scene;
  scenes::SceneObject box;
  box.name = "box";
  box.mesh = scenes::MakeBox(Eigen::Vector3d(2, 1, 1));
  scene.objects.push_back(box);
  scenes::ExportGlb(scene, glb.string());
}

TEST(Preflight, AcceptsAGoodGltf) {
  const fs::path dir = Folder("good_gltf");
  WriteBox(dir / "box.glb");
  const Scenario s = LoadScenarioFile(GltfScenario(dir, "box.glb"));
  const PreflightReport r = Preflight(s, {});
  EXPECT_EQ(r.memory.world_triangles, 12u);
}

TEST(Preflight, RefusesATruncatedGlb) {
  const fs::path dir = Folder("truncated_glb");
  WriteBox(dir / "box.glb");
  const auto size = fs::file_size(dir / "box.glb");
  fs::resize_file(dir / "box.glb", size / 2);
  const fs::path file = GltfScenario(dir, "box.glb");
  const Scenario s = LoadScenarioFile(file);  // the loader only checks that the file exists (today's validate)
  const std::string e = PreflightError(s);
  EXPECT_EQ(e.rfind(file.string() + ":6:13: key 'world.objects[0].gltf': expected a readable glTF 2.0 file", 0), 0u)
      << e;
  EXPECT_NE(e.find("box.glb"), std::string::npos) << e;
}

TEST(Preflight, RefusesAMalformedGltf) {
  const fs::path dir = Folder("malformed_gltf");
  Write(dir / "m.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
  const fs::path file = GltfScenario(dir, "m.gltf");
  const std::string e = PreflightError(LoadScenarioFile(file));
  EXPECT_EQ(e.rfind(file.string() + ":6:13: key 'world.objects[0].gltf'", 0), 0u) << e;
}

TEST(Preflight, RefusesAFileThatIsNoGltf) {
  const fs::path dir = Folder("not_gltf");
  Write(dir / "notes.txt", "these are my survey notes, not a mesh\n");
  const fs::path file = GltfScenario(dir, "notes.txt");
  const std::string e = PreflightError(LoadScenarioFile(file));
  EXPECT_EQ(e.rfind(file.string() + ":6:13: key 'world.objects[0].gltf'", 0), 0u) << e;
  EXPECT_NE(e.find("notes.txt"), std::string::npos) << e;
}

// ---- the pre-flight: world size ----

const char* kBigSeabed =
    "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: bed\n      seabed:\n"
    "        extent_m: [10000, 10000]\n        resolution_m: 0.5\n";

TEST(Preflight, SeabedOverTheCellLimitIsLocatedAtLoad) {
  // today: loads (the limit is found only when `run` generates the seabed, as "<input>: key 'seabed.resolution_m'")
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: bed\n      seabed:\n"
                      "        extent_m: [10001, 300]\n        resolution_m: 0.5\n"),
            "s.yaml:8:23: key 'world.objects[0].seabed.resolution_m': expected at most 20000 cells per side, found "
            "20002 cells along x (extent_m [10001, 300] at 0.5 m)");
}

TEST(Preflight, SeabedOverTheCellLimitInCode) {
  Scenario s;
  s.world = scenes::BuiltinWorld("pockmarks");
  s.world.objects[0].seabed->resolution_m = 0.01;  // 30000 cells per side
  EXPECT_EQ(PreflightError(s).rfind("<input>: key 'world.objects[0].seabed.resolution_m': expected at most 20000", 0),
            0u)
      << PreflightError(s);
}

TEST(Preflight, RefusesAWorldThatCannotFitInMemory) {
  // 10 km × 10 km at 0.5 m: 4e8 cells, within the cell limit; `run` died with std::bad_alloc
  const Scenario s = LoadScenarioString(kBigSeabed, "s.yaml", ".");
  PreflightOptions options;
  options.max_memory_gb = 16.0;
  const std::string e = PreflightError(s, options);
  EXPECT_EQ(e.rfind("s.yaml:8:23: key 'world.objects[0].seabed.resolution_m': expected a run that fits in 16 GB "
                    "(the limit given; raise it with --max-memory-gb), found an estimated ≈ ",
                    0),
            0u)
      << e;
  EXPECT_NE(e.find("800.0 M triangles"), std::string::npos) << e;
  // a limit large enough lets it through the memory check (nothing is generated: seabeds never are)
  options.max_memory_gb = 1e6;
  const PreflightReport r = Preflight(s, options);
  EXPECT_GT(r.memory.world_bytes, 16e9);
  EXPECT_GE(r.memory.world_triangles, 800'000'000u);  // + the boulders
  EXPECT_LT(r.memory.world_triangles, 800'100'000u);
}

TEST(Preflight, SeabedMeshCountsAreExact) {
  scenes::SeabedConfig c;
  c.extent_m = {61.0, 40.0};
  c.resolution_m = 0.5;
  c.tile_size_m = 25.0;  // 3 × 2 tiles, the last ones partial
  c.boulders = 3;
  const scenes::Scene scene = scenes::GenerateSeabed(c, 7);
  std::uint64_t vertices = 0, triangles = 0;
  for (const auto& o : scene.objects) {
    vertices += o.mesh.vertices.size();
    triangles += o.mesh.triangles.size();
  }
  const scenes::SeabedMeshSize m = scenes::EstimateSeabedMesh(c);
  EXPECT_EQ(m.cells, 122u * 80u);
  EXPECT_EQ(m.vertices, vertices);
  EXPECT_EQ(m.triangles, triangles);
}

TEST(Preflight, TheDefaultLimitComesFromTheMachine) {
  const fs::path dir = Folder("meminfo");
  Write(dir / "meminfo", "MemFree:  1 kB\nMemTotal:       1000000 kB\n");
  Write(dir / "max", "max\n");
  EXPECT_DOUBLE_EQ(DefaultMaxMemoryGb(dir / "meminfo", dir / "max"), 0.8 * 1.024);
  Write(dir / "cgroup", "500000000\n");
  EXPECT_DOUBLE_EQ(DefaultMaxMemoryGb(dir / "meminfo", dir / "cgroup"), 0.4);
  EXPECT_EQ(DefaultMaxMemoryGb(dir / "none", dir / "none"), 0.0);
}

TEST(Preflight, LongSurveysAreSensingBound) {
  // a 256-beam multibeam at 50 Hz for 50 h without a mission end: the records dominate, and the error points there
  Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nduration_s: 180000\nstop_at_mission_end: false\nworld:\n  objects:\n"
      "    - {name: bed, seabed: {extent_m: [100, 100]}}\nsensors:\n  mbes: {ping_rate_hz: 50}\n",
      "s.yaml", ".");
  PreflightOptions options;
  options.max_memory_gb = 8.0;
  const std::string e = PreflightError(s, options);
  EXPECT_EQ(e.rfind("s.yaml:9:9: key 'sensors.mbes': expected a run that fits in 8.0 GB", 0), 0u) << e;
  // the mission's end bounds the sensing time when the run stops there
  s.stop_at_mission_end = true;
  const MemoryEstimate m = EstimateRunMemory(s, 0, 0);
  EXPECT_LT(m.sensing_duration_s, 5000.0);
  EXPECT_NO_THROW(Preflight(s, options));
}

TEST(Preflight, GeneratorErrorsCarryTheObjectsKeyPath) {
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - name: quay\n      harbour:\n"
      "        quay_length_m: 10000\n        seabed_resolution_m: 0.4\n",
      "s.yaml", ".");
  PreflightOptions options;
  options.max_memory_gb = 1e6;
  EXPECT_EQ(PreflightError(s, options),
            "s.yaml:8:30: key 'world.objects[0].harbour.seabed_resolution_m': expected at most 20000 cells per side, "
            "found 25000.000000");
  // today: `validate` accepts a bend that does not fit, `run` refuses it as "<input>: key 'pipes.bend_radius_m'"
  const Scenario pipes = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nworld:\n  objects:\n    - {name: tank, tank: {}}\n"
      "    - name: pipes\n      pipes: {width_m: 3, bend_radius_m: 2}\n",
      "s.yaml", ".");
  const std::string e = PreflightError(pipes);
  EXPECT_EQ(e.rfind("s.yaml:7:42: key 'world.objects[1].pipes.bend_radius_m': expected pipe radius", 0), 0u) << e;
}

TEST(Preflight, RefusesWhatRunsSetUpRefuses) {
  // altitude mode in open water: the vehicle simulator refuses it when `run` starts
  const Scenario s = LoadScenarioString("schema_version: 1\nrandom_seed: 1\nmission:\n  vertical_mode: altitude\n",
                                        "s.yaml", ".");
  EXPECT_EQ(PreflightError(s).rfind("s.yaml:4:18: key 'mission.vertical_mode'", 0), 0u) << PreflightError(s);
}

TEST(Preflight, TheDefaultScenarioPasses) {
  PreflightOptions options;
  options.max_memory_gb = 4.0;
  const PreflightReport r = Preflight(DefaultScenario(), options);
  EXPECT_GT(r.memory.total_bytes(), 0.0);
  EXPECT_LT(r.memory.total_bytes(), 4e9);
}

TEST(Preflight, EstimatesMatchTheCalibration) {
  // the measured peak RSS of preflight.cpp's table: the estimate is at least that, and not far above it
  std::ifstream in(std::string(SEATWIN_TEST_SOURCE_DIR) + "/scenarios/reference/pockmarks_survey.yaml");
  const std::string full((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(full.find("duration_s: 20000.0"), std::string::npos);
  std::string first_600_s = full;
  first_600_s.replace(first_600_s.find("duration_s: 20000.0"), 19, "duration_s: 600.0");
  const Scenario s = LoadScenarioString(full, "s.yaml", ".");
  const PreflightReport full_report = Preflight(s, {.max_memory_gb = 1e6});
  EXPECT_GE(full_report.memory.total_bytes() / 1e9, 8.26);
  EXPECT_LE(full_report.memory.total_bytes() / 1e9, 1.25 * 8.26);
  const PreflightReport slice = Preflight(LoadScenarioString(first_600_s, "s.yaml", "."), {.max_memory_gb = 1e6});
  EXPECT_GE(slice.memory.total_bytes() / 1e9, 0.97);
  EXPECT_LE(slice.memory.total_bytes() / 1e9, 1.25 * 0.97);
  // the 2 km × 2 km world without sensors
  const double world_gb = EstimateRunMemory(Scenario{}, 4008u * 4008u, 2u * 4000u * 4000u).total_bytes() / 1e9;
  EXPECT_GE(world_gb, 2.45);
  EXPECT_LE(world_gb, 1.25 * 2.45);
}

// ---- sound-speed profiles ----

TEST(SoundSpeedProfile, SpeedsOnlyAreAccepted) {
  // today: "key 'sensors.mbes.sound_speed_profile.temperature_degc': expected 3 values, found [13]"
  const Scenario s = LoadScenarioString(
      "schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    sound_speed_profile:\n"
      "      depth_m: [0, 20, 50]\n      sound_speed_mps: [1510, 1500, 1490]\n",
      "s.yaml", ".");
  const sensors::mbes::SoundSpeedProfile p(s.sensors.mbes->model.sound_speed_profile);
  EXPECT_DOUBLE_EQ(p.SpeedAt(-5.0), 1510.0);
  EXPECT_DOUBLE_EQ(p.SpeedAt(80.0), 1490.0);
  EXPECT_NEAR(p.SpeedAt(10.2), 1505.0, 0.5);
  // absorption: the defaults, the same at every depth
  EXPECT_DOUBLE_EQ(p.TemperatureAt(30.0), 13.0);
  EXPECT_DOUBLE_EQ(p.SalinityAt(30.0), 38.0);
}

TEST(SoundSpeedProfile, OneValueForTheWholeColumn) {
  sensors::mbes::SoundSpeedProfileConfig c;
  c.depth_m = {0.0, 100.0};
  c.temperature_degc = {15.0, 15.0};
  c.salinity_ppt = {37.0};  // today: "expected 2 values, found [37]"
  c.Validate("ssp");
  const sensors::mbes::SoundSpeedProfile p(c);
  EXPECT_DOUBLE_EQ(p.SalinityAt(50.0), 37.0);
  EXPECT_GT(p.SpeedAt(99.0), p.SpeedAt(1.0));  // Mackenzie: deeper is faster at equal T and S
  // a single temperature only with the speeds given (it would set them otherwise)
  c.temperature_degc = {15.0};
  EXPECT_THROW(c.Validate("ssp"), sim::InputError);
  c.sound_speed_mps = {1505.0, 1495.0};
  c.Validate("ssp");
  const sensors::mbes::SoundSpeedProfile q(c);
  EXPECT_DOUBLE_EQ(q.TemperatureAt(70.0), 15.0);
  EXPECT_DOUBLE_EQ(q.SpeedAt(-1.0), 1505.0);
}

TEST(SoundSpeedProfile, ErrorsSayWhichFormsAreAccepted) {
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    sound_speed_profile:\n"
                      "      depth_m: [0, 20, 50]\n      temperature_degc: [14, 13]\n"),
            "s.yaml:7:25: key 'sensors.mbes.sound_speed_profile.temperature_degc': expected 3 values (one per "
            "depth_m), or sound_speed_mps with one speed per depth, found [14, 13]");
  EXPECT_EQ(LoadError("schema_version: 1\nrandom_seed: 1\nsensors:\n  mbes:\n    sound_speed_profile:\n"
                      "      depth_m: [0, 20, 50]\n      sound_speed_mps: [1500, 1490]\n"),
            "s.yaml:7:24: key 'sensors.mbes.sound_speed_profile.sound_speed_mps': expected 3 values (one per "
            "depth_m), or none (speeds from temperature_degc and salinity_ppt), found [1500, 1490]");
}

}  // namespace
}  // namespace seatwin::scenarios
