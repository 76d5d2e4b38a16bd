#pragma once
/// @file
/// The scenario's `world:` section and the built-in named worlds.
///
/// A world is a list of objects, each either a generator with its parameters or a glTF file, placed in
/// the world frame W (NED, metres; z is DOWN, so a seabed 30 m deep lies at z = +30) by its pose X_WO:
///
///     world:
///       objects:
///         - name: bed                      # unique; prefixes the scene object names ("bed/tile_0_0")
///           seabed: {extent_m: [300, 300], resolution_m: 0.5, depth_m: 40}
///           X_WO: {translation_m: [0, 0, 0], rpy_deg: [0, 0, 0]}
///         - name: wreck
///           gltf: assets/wreck.glb         # relative to the scenario file's folder
///           X_WO: {translation_m: [10, -5, 38], rpy_deg: [0, 0, 45]}
///
/// An object's kind is given by the one section it holds (`seabed`, `harbour`, `pipes`, `tank` or `gltf`);
/// the optional `generator:` key may name it explicitly and must then agree. A generator section may be
/// empty (`tank: {}`) to take all defaults. Each object's generator seed is
/// Mix64(Mix64(world seed) ^ StreamId(name)), so objects are independent and reordering them changes nothing.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenes/harbour.h"
#include "scenes/pipes.h"
#include "scenes/scene.h"
#include "scenes/seabed.h"
#include "scenes/tank.h"
#include "sim/config.h"
#include "sim/diagnostics.h"

namespace seatwin::scenes {

/// One object of the world.
struct WorldObjectConfig {
  std::string name;                      ///< unique, non-empty, no '/'
  std::optional<std::string> generator;  ///< seabed | harbour | pipes | tank | gltf (optional, see above)
  std::optional<SeabedConfig> seabed;
  std::optional<HarbourConfig> harbour;
  std::optional<PipesConfig> pipes;
  std::optional<TankConfig> tank;
  std::optional<std::string> gltf;  ///< path of a .gltf/.glb file, relative to the scenario's folder
  sim::PoseConfig X_WO;             ///< pose of the object frame O in W

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &name);
    a->Visit("generator", &generator, sim::OneOf{{"seabed", "harbour", "pipes", "tank", "gltf"}});
    a->Visit("seabed", &seabed);
    a->Visit("harbour", &harbour);
    a->Visit("pipes", &pipes);
    a->Visit("tank", &tank);
    a->Visit("gltf", &gltf);
    a->Visit("X_WO", &X_WO);
  }

  /// The object's kind ("seabed", …, "gltf").
  /// @throws sim::InputError (key `key_path`, or `key_path`.generator) unless exactly one section is
  /// present and agrees with `generator`.
  std::string Kind(const std::string& key_path) const;
  /// Kind() with the key path "world.objects '<name>'".
  std::string Kind() const { return Kind("world.objects '" + name + "'"); }
  bool operator==(const WorldObjectConfig&) const = default;
};

/// The `world:` section.
struct WorldConfig {
  std::vector<WorldObjectConfig> objects;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("objects", &objects);
  }

  /// Checks what can be checked without generating or reading anything: names, kinds, and every
  /// seabed's parameters (SeabedConfig::Validate: the cell limit, ranges).
  /// @throws sim::InputError for duplicate or empty names, objects whose kind is ambiguous and invalid
  /// seabeds, with the full key path ("world.objects[1].seabed.resolution_m").
  void Validate() const;
  bool operator==(const WorldConfig&) const = default;
};

/// Generates / imports every object and places it in W. glTF paths are resolved against `base_dir`
/// (the scenario file's folder; "" = current directory). Warnings (e.g. skipped non-triangle glTF
/// primitives) go to `diagnostics` when non-null.
/// @throws sim::InputError for invalid configs or unreadable / malformed glTF files, with the object's
/// full key path (see BuildWorldObject).
Scene BuildWorld(const WorldConfig& config, std::uint64_t seed, const std::string& base_dir,
                 sim::Diagnostics* diagnostics);

/// "world.objects[i]": the key path of object i of the `world:` section.
std::string WorldObjectKey(std::size_t index);

/// Generates / imports object `index` of a world, in its own frame O (BuildWorld places it by X_WO);
/// `world_seed` as for BuildWorld. @pre config.Validate() passed for its world.
/// @throws sim::InputError with the object's full key path: a generator's own check as
/// "world.objects[i].harbour.seabed_resolution_m"; an unreadable, truncated or malformed glTF file (or a
/// file that is no glTF at all) as "world.objects[i].gltf", the asset's path and the reason in the message.
Scene BuildWorldObject(const WorldObjectConfig& config, std::size_t index, std::uint64_t world_seed,
                       const std::string& base_dir, sim::Diagnostics* diagnostics);

/// Mesh size of a generated object, computed from its parameters without generating it.
struct MeshSize {
  std::uint64_t vertices = 0;
  std::uint64_t triangles = 0;
};

/// The mesh size object `config` will have, for the generators whose size grows with their parameters
/// (seabed: exact; harbour: its seabed grid, walls and blocks, an upper bound); nullopt for the others
/// (pipes, tank: bounded by their parameter ranges; glTF: known once imported).
std::optional<MeshSize> EstimateGeneratedMesh(const WorldObjectConfig& config);

/// The built-in worlds, by name: "seabed" (250 m × 250 m at 0.5 m, all features), "pockmarks" (a
/// 300 m × 300 m pockmark field), "harbour", "pipes", "tank", and "seabed_1km2" (1 km² at 0.25 m, 32 M
/// triangles: the benchmark world).
/// @throws sim::InputError for an unknown name (listing the known ones).
WorldConfig BuiltinWorld(const std::string& name);

/// The names BuiltinWorld accepts, in a stable order.
std::vector<std::string> BuiltinWorldNames();

}  // namespace seatwin::scenes
