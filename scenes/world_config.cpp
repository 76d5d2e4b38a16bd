#include "scenes/world_config.h"

#include <algorithm>
#include <cmath>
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

// `e` with its key path `k` renamed `prefix.k`; its body "key 'k': expected E, found F" (sim/error.cpp's
// form for an error with a key path) is rebuilt around the new key
sim::InputError WithKeyPrefix(const sim::InputError& e, const std::string& prefix) {
  const std::string key = prefix + "." + e.key_path();
  const std::string head = "key '" + e.key_path() + "': expected ";
  const std::string& body = e.body();
  const std::size_t found = body.find(", found ", head.size());
  if (body.rfind(head, 0) == 0 && found != std::string::npos)
    return sim::InputError(e.where(), key, body.substr(head.size(), found - head.size()),
                           body.substr(found + std::string(", found ").size()));
  return sim::InputError(e.where(), key, "a valid value", body);
}

}  // namespace

std::string WorldObjectConfig::Kind(const std::string& key) const {
  std::vector<std::string> present;
  if (seabed) present.push_back("seabed");
  if (harbour) present.push_back("harbour");
  if (pipes) present.push_back("pipes");
  if (tank) present.push_back("tank");
  if (gltf) present.push_back("gltf");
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
    if (o.Kind(Key(i)) == "seabed") o.seabed.value_or(SeabedConfig{}).Validate(Key(i) + ".seabed");
  }
}

std::string WorldObjectKey(std::size_t index) { return Key(index); }

Scene BuildWorldObject(const WorldObjectConfig& o, std::size_t index, std::uint64_t seed, const std::string& base_dir,
                       sim::Diagnostics* diagnostics) {
  const std::uint64_t object_seed = sim::Mix64(sim::Mix64(seed) ^ sim::StreamId(o.name));
  const std::string key = Key(index);
  const std::string kind = o.Kind(key);
  if (kind == "gltf") {
    // relative glTF paths are relative to the scenario's folder
    std::filesystem::path p(*o.gltf);
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    try {
      return ImportGltf(p.string(), diagnostics);
    } catch (const sim::InputError& e) {
      // (the message names the asset's path and what is wrong with it)
      throw sim::InputError(e.where().line > 0 ? e.where() : sim::FileLocation{}, key + ".gltf",
                            "a readable glTF 2.0 file (.gltf or .glb)", e.what());
    }
  }
  try {
    if (kind == "seabed") return GenerateSeabed(o.seabed.value_or(SeabedConfig{}), object_seed);
    if (kind == "harbour") return GenerateHarbour(o.harbour.value_or(HarbourConfig{}), object_seed);
    if (kind == "pipes") return GeneratePipes(o.pipes.value_or(PipesConfig{}), object_seed);
    return GenerateTank(o.tank.value_or(TankConfig{}), object_seed);
  } catch (const sim::InputError& e) {
    // the generators name their own keys ("harbour.seabed_resolution_m"): prefix the object's
    if (e.key_path().rfind(kind + ".", 0) == 0) throw WithKeyPrefix(e, key);
    throw;
  }
}

Scene BuildWorld(const WorldConfig& config, std::uint64_t seed, const std::string& base_dir,
                 sim::Diagnostics* diagnostics) {
  config.Validate();
  Scene world;
  world.materials.clear();
  for (std::size_t i = 0; i < config.objects.size(); ++i) {
    const WorldObjectConfig& o = config.objects[i];
    Scene part = BuildWorldObject(o, i, seed, base_dir, diagnostics);
    AppendScene(&world, std::move(part), MakeTransform(o.X_WO.translation_m, o.X_WO.rpy_deg), o.name + "/");
  }
  if (world.materials.empty()) world.materials.push_back(Material{});
  return world;
}

std::optional<MeshSize> EstimateGeneratedMesh(const WorldObjectConfig& o) {
  const std::string kind = o.Kind();
  if (kind == "seabed") {
    const SeabedMeshSize s = EstimateSeabedMesh(o.seabed.value_or(SeabedConfig{}));
    return MeshSize{s.vertices, s.triangles};
  }
  if (kind != "harbour") return std::nullopt;
  // as GenerateHarbour builds it: the seabed grid, two wall boxes, the blocks, the breakwater's prism and
  // armour cubes (a box: 8 vertices, 12 triangles; the prism of a 4-gon: at most 16 and 12)
  const HarbourConfig c = o.harbour.value_or(HarbourConfig{});
  const double reach_x = c.quay_length_m, reach_y = std::max(c.return_length_m, c.seabed_extent_m);
  const double nx = std::max(2.0, std::round((reach_x + 1.0) / c.seabed_resolution_m) + 1.0);
  const double ny = std::max(2.0, std::round((reach_y + 1.0) / c.seabed_resolution_m) + 1.0);
  const double boxes = 2.0 + c.blocks + (c.breakwater ? std::floor(c.breakwater_length_m / 2.0) : 0.0);
  MeshSize m;
  m.vertices = static_cast<std::uint64_t>(nx * ny + 8.0 * boxes + 16.0);
  m.triangles = static_cast<std::uint64_t>(2.0 * (nx - 1.0) * (ny - 1.0) + 12.0 * boxes + 12.0);
  return m;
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
