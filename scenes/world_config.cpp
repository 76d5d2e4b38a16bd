#include "scenes/world_config.h"

#include <filesystem>
#include <set>
#include <utility>

#include "scenes/gltf_io.h"
#include "scenes/mesh_builders.h"
#include "scenes/scene_utils.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::scenes {
namespace {

WorldObjectConfig Object(const std::string& name) {
  WorldObjectConfig o;
  o.name = name;
  return o;
}

template <class T>
WorldObjectConfig WithSection(WorldObjectConfig o, std::optional<T> WorldObjectConfig::*section, const T& value) {
  o.*section = value;
  return o;
}

std::string Key(std::size_t i) { return "world.objects[" + std::to_string(i) + "]"; }

}  // namespace

std::string WorldObjectConfig::Kind() const {
  std::vector<std::string> present;
  if (seabed) present.push_back("seabed");
  if (harbour) present.push_back("harbour");
  if (pipes) present.push_back("pipes");
  if (tank) present.push_back("tank");
  if (gltf) present.push_back("gltf");
  const std::string key = "world.objects '" + name + "'";
  if (present.size() > 1)
    throw sim::InputError(sim::FileLocation{}, key, "exactly one of seabed, harbour, pipes, tank, gltf",
                          present[0] + " and " + present[1]);
  if (present.empty()) {
    // a bare generator name takes that generator's defaults
    if (generator && *generator != "gltf") return *generator;
    throw sim::InputError(sim::FileLocation{}, key, "one of seabed, harbour, pipes, tank, gltf", "none");
  }
  if (generator && *generator != present[0])
    throw sim::InputError(sim::FileLocation{}, key + ".generator", "'" + present[0] + "' (the section present)",
                          "'" + *generator + "'");
  return present[0];
}

void WorldConfig::Validate() const {
  std::set<std::string> names;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    if (o.name.empty() || o.name.find('/') != std::string::npos)
      throw sim::InputError(sim::FileLocation{}, Key(i) + ".name", "a non-empty name without '/'", "'" + o.name + "'");
    if (!names.insert(o.name).second)
      throw sim::InputError(sim::FileLocation{}, Key(i) + ".name", "a unique name", "duplicate '" + o.name + "'");
    (void)o.Kind();
  }
}

Scene BuildWorld(const WorldConfig& config, std::uint64_t seed, const std::string& base_dir,
                 sim::Diagnostics* diagnostics) {
  config.Validate();
  Scene world;
  world.materials.clear();
  for (const WorldObjectConfig& o : config.objects) {
    const std::uint64_t object_seed = sim::Mix64(sim::Mix64(seed) ^ sim::StreamId(o.name));
    const std::string kind = o.Kind();
    Scene part;
    if (kind == "seabed") {
      part = GenerateSeabed(o.seabed.value_or(SeabedConfig{}), object_seed);
    } else if (kind == "harbour") {
      part = GenerateHarbour(o.harbour.value_or(HarbourConfig{}), object_seed);
    } else if (kind == "pipes") {
      part = GeneratePipes(o.pipes.value_or(PipesConfig{}), object_seed);
    } else if (kind == "tank") {
      part = GenerateTank(o.tank.value_or(TankConfig{}), object_seed);
    } else {
      // relative glTF paths are relative to the scenario's folder
      std::filesystem::path p(*o.gltf);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      part = ImportGltf(p.string(), diagnostics);
    }
    AppendScene(&world, std::move(part), MakeTransform(o.X_WO.translation_m, o.X_WO.rpy_deg), o.name + "/");
  }
  if (world.materials.empty()) world.materials.push_back(Material{});
  return world;
}

std::vector<std::string> BuiltinWorldNames() {
  return {"seabed", "pockmarks", "harbour", "pipes", "tank", "seabed_1km2"};
}

WorldConfig BuiltinWorld(const std::string& name) {
  WorldConfig w;
  if (name == "seabed") {
    SeabedConfig s;
    s.extent_m = {250.0, 250.0};
    s.resolution_m = 0.5;
    w.objects.push_back(WithSection(Object("seabed"), &WorldObjectConfig::seabed, s));
  } else if (name == "pockmarks") {
    SeabedConfig s;
    s.extent_m = {300.0, 300.0};
    s.resolution_m = 0.5;
    s.relief_m = 0.6;
    s.random_pockmarks = 14;
    s.boulders = 10;
    s.cliff = false;
    s.lava_ridge = false;
    s.pockmarks = {PockmarkConfig{Eigen::Vector2d(0.0, 0.0), 40.0, 4.0}};
    w.objects.push_back(WithSection(Object("pockmarks"), &WorldObjectConfig::seabed, s));
  } else if (name == "harbour") {
    w.objects.push_back(WithSection(Object("harbour"), &WorldObjectConfig::harbour, HarbourConfig{}));
  } else if (name == "pipes") {
    // the structure on the floor of a 10 m deep basin
    WorldObjectConfig o = WithSection(Object("pipes"), &WorldObjectConfig::pipes, PipesConfig{});
    o.X_WO.translation_m = {0.0, 0.0, 10.0};
    w.objects.push_back(o);
  } else if (name == "tank") {
    w.objects.push_back(WithSection(Object("tank"), &WorldObjectConfig::tank, TankConfig{}));
  } else if (name == "seabed_1km2") {
    SeabedConfig s;
    s.extent_m = {1000.0, 1000.0};
    s.resolution_m = 0.25;
    s.tile_size_m = 250.0;
    s.random_pockmarks = 20;
    s.boulders = 400;
    s.cliff_offset_m = 150.0;
    s.ridge_start_m = {-350.0, -300.0};
    s.ridge_length_m = 500.0;
    s.ridge_width_m = 30.0;
    s.ridge_meander_m = 25.0;
    w.objects.push_back(WithSection(Object("seabed"), &WorldObjectConfig::seabed, s));
  } else {
    std::string known;
    for (const auto& n : BuiltinWorldNames()) known += (known.empty() ? "" : ", ") + n;
    throw sim::InputError(sim::FileLocation{}, "world", "a built-in world name (" + known + ")", "'" + name + "'");
  }
  return w;
}

}  // namespace seatwin::scenes
