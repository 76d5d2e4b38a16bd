#pragma once
/// @file
/// Limits on hostile inputs (docs/reliability.md): a file that declares more than these is refused up front,
/// before any large allocation, with a located `InputError` that names the limit — never a crash, an
/// exhausted memory or a machine swapping. The limits sit far above anything a real input needs (the
/// largest scenario of the repository has ≈ 700 YAML nodes and nests 7 deep; the largest glTF asset is
/// a few MB); memory itself is bounded by the preflight's model (scenarios/preflight.h, --max-memory-gb).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "sim/error.h"

namespace seatwin::sim {

/// A scenario (YAML) file: at most this many bytes.
inline constexpr std::uint64_t kMaxScenarioFileBytes = 16ull << 20;
/// A scenario: mappings and sequences nested at most this deep.
inline constexpr int kMaxYamlDepth = 64;
/// A scenario: at most this many nodes, counted with every alias expanded where it is used (so a
/// "billion laughs" of nested aliases is refused, not walked).
inline constexpr std::uint64_t kMaxYamlNodes = 1'000'000;
/// A glTF file (.gltf or .glb) and each external buffer it names: at most this many bytes.
inline constexpr std::uint64_t kMaxGltfFileBytes = 2ull << 30;
/// JSON (a glTF document, a calibration or manifest file): arrays and objects nested at most this deep.
inline constexpr int kMaxJsonDepth = 128;
/// A glTF accessor: at most this many elements (vertices of one primitive, indices of one primitive).
inline constexpr std::uint64_t kMaxGltfAccessorElements = 100'000'000;

/// The bytes of a regular file of at most `max_bytes` bytes; `limit_name` names the limit in the error.
/// @throws InputError (located at the file) when the file cannot be opened, is not a regular file (a
/// device such as /dev/zero, a folder, a FIFO) or is larger than `max_bytes`.
std::string ReadFileCapped(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& limit_name);

/// @throws InputError located at the first bracket (file:line:col) where JSON `text` nests `[`/`{` deeper
/// than `max_depth` (strings are skipped; the text need not be valid JSON: the parser judges that).
void CheckJsonDepth(std::string_view text, int max_depth, const std::string& file);

}  // namespace seatwin::sim
