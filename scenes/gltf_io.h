#pragma once
/// @file
/// glTF 2.0 import (.gltf and .glb) and export (.glb) of scenes. tinygltf stays inside gltf_io.cpp.
///
/// Frames: glTF is right-handed, +Y up, +Z forward, −X right (glTF 2.0 §3.4), metres. Our world W is NED.
/// The one conversion, `GltfToNed`, maps glTF's forward to north, right to east and up to −down:
///     x_N = +z_gltf,   y_E = −x_gltf,   z_D = −y_gltf        (a proper rotation, det = +1)
/// It is a signed permutation, so converting NED → glTF → NED is exact in floating point.
///
/// Import: every mesh primitive of type TRIANGLES (also TRIANGLE_STRIP / TRIANGLE_FAN, converted) of every
/// node of the default scene becomes one SceneObject named after its node ("<node>" or "<node>#<k>" for the
/// k-th primitive), with the node hierarchy's transforms applied, then GltfToNed. Points and lines are
/// skipped with a "scenes.gltf_skipped_primitive" warning. Mirroring node transforms flip the winding back.
///
/// Materials travel in the material's `extras`:
///     "extras": {"seatwin": {"reflectance": 0.5, "specular": 0.0, "specular_exponent": 20.0,
///                            "backscatter_mu_db": -27.0}}
/// Missing keys take Material's defaults, except `reflectance`, which falls back to the mean of the
/// baseColorFactor's RGB. Export also writes baseColorFactor = reflectance (grey), so a viewer shows it.

#include <Eigen/Core>
#include <string>

#include "scenes/scene.h"
#include "sim/diagnostics.h"

namespace seatwin::scenes {

/// R_WG: the rotation taking glTF coordinates (Y-up) to NED, p_W = R_WG · p_G (see the file comment).
Eigen::Matrix3d GltfToNed();

/// Loads a .gltf (JSON, external or embedded buffers) or .glb file into a scene in W.
/// @throws sim::InputError naming the file: unreadable, syntax error, unsupported feature (required
/// extensions such as Draco, sparse accessors, non-float positions), or out-of-range indices.
/// Limits (sim/input_limits.h, docs/reliability.md): the file and each external buffer at most
/// kMaxGltfFileBytes, regular files only; JSON nested at most kMaxJsonDepth; an accessor at most
/// kMaxGltfAccessorElements elements and inside its buffer view and buffer (overflow-checked), all refused
/// before any allocation sized by the file's declarations.
Scene ImportGltf(const std::string& path, sim::Diagnostics* diagnostics = nullptr);

/// ImportGltf of bytes already in memory (`binary`: a .glb), named `name` in errors, external buffers
/// resolved against `base_dir`.
Scene ImportGltfBytes(const std::string& bytes, bool binary, const std::string& name, const std::string& base_dir,
                      sim::Diagnostics* diagnostics = nullptr);

/// Writes the scene as a binary .glb: one node and one mesh per object, materials with their extras.
/// @throws sim::InputError when the file cannot be written.
void ExportGlb(const Scene& scene, const std::string& path);

}  // namespace seatwin::scenes
